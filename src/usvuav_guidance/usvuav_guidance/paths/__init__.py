"""The ship's references, one per path kind, each registered by name (entry-point group usvuav.path,
selected by ``guidance.usv.mode``) and owning its parameters (under ``usv.``): the waypoint path of
Section 5.1 and the yaw-rate profile of Section 5.2. What one is: ``usvuav_guidance.interfaces``."""
