"""The ROS 2 nodes: thin rclpy adapters around the numerics, one node class per module."""
