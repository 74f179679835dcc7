"""A ros2cli-compatible subset for installs that have rclpy but no ros2cli."""
