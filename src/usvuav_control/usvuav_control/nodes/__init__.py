"""The ROS 2 nodes of usvuav_control: the two controllers and the quantizer channel (the link)."""
