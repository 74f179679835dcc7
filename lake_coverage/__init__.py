"""Full-coverage route planning for lake-cleaning boats (the ROS-free core lives here)."""
