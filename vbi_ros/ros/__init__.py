"""The ROS 2 nodes (rclpy) and their shared frame (:mod:`.process`)."""

# the public submodules (imported on use, not here)
__all__ = ["flow", "interfaces", "launch_plan", "markers", "monitor_node", "play_node", "process",
           "qos", "recorder_node", "sim_node", "spawn"]
