"""usvuav_msgs_py: the one place for topic names, QoS profiles, message packing and parameters."""
