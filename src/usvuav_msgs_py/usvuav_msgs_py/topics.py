"""Topic names of the system (relative names, so a namespace moves the whole system)."""

CLOCK = "/clock"  # rosgraph_msgs/Clock: absolute, ROS time sources listen here
DIAGNOSTICS = "diagnostics"  # diagnostic_msgs/DiagnosticArray: link and plant statistics
GUIDANCE_STATUS = "guidance/status"  # diagnostic_msgs/DiagnosticArray: progress, finished, phase

USV_POSE = "usv/pose"  # geometry_msgs/PoseStamped, frame map
USV_TWIST = "usv/twist"  # geometry_msgs/TwistStamped, frame usv/base_link
USV_REF_POSE = "usv/reference/pose"  # LVS pose (x_sl, y_sl, psi_sl)
USV_REF_TWIST = "usv/reference/twist"  # LVS velocity (u_sl, 0, r_sl)
USV_CMD_RAW = "usv/cmd_raw"  # geometry_msgs/WrenchStamped: controller output (tau_u, tau_r)
USV_CMD = "usv/cmd"  # geometry_msgs/WrenchStamped: what the link delivers to the plant

USV_FRAME = "usv/base_link"
LVS_FRAME = "usv/lvs"
MAP_FRAME = "map"

# every topic of the ship's loop, with its type: what the recorder records
USV_TOPICS = {
    CLOCK: "rosgraph_msgs/msg/Clock",
    USV_POSE: "geometry_msgs/msg/PoseStamped",
    USV_TWIST: "geometry_msgs/msg/TwistStamped",
    USV_REF_POSE: "geometry_msgs/msg/PoseStamped",
    USV_REF_TWIST: "geometry_msgs/msg/TwistStamped",
    USV_CMD_RAW: "geometry_msgs/msg/WrenchStamped",
    USV_CMD: "geometry_msgs/msg/WrenchStamped",
    GUIDANCE_STATUS: "diagnostic_msgs/msg/DiagnosticArray",
    DIAGNOSTICS: "diagnostic_msgs/msg/DiagnosticArray",
}


def resolve(name: str, namespace: str = "") -> str:
    """Fully qualified name of a topic under a namespace ("" or "/ns")."""
    if name.startswith("/"):
        return name
    ns = namespace.rstrip("/")
    return f"{ns}/{name}" if ns else f"/{name}"


def recorded_topics(namespace: str = "") -> dict:
    """Absolute topic name -> type for the recorder."""
    return {resolve(k, namespace): v for k, v in USV_TOPICS.items()}
