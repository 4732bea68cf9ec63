"""usvuav_control: adaptive fuzzy DSC controllers, the hysteresis quantizer and the link node."""
