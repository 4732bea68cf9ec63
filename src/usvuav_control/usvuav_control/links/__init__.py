"""The links between a controller and its actuators: quantizers, triggers and the continuous link,
each registered by name (entry-point group usvuav.link), and the link's faults."""
