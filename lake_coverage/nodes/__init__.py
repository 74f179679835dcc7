"""The ROS 2 nodes: parameters, QoS and message conversion around the core."""
