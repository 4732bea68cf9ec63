"""Topic names of the system (relative names, so a namespace moves the whole system)."""

CLOCK = "clock"  # rosgraph_msgs/Clock: /clock without a namespace (remap for use_sim_time under one)
DIAGNOSTICS = "diagnostics"  # diagnostic_msgs/DiagnosticArray: link and plant statistics
GUIDANCE_STATUS = "guidance/status"  # diagnostic_msgs/DiagnosticArray: progress, finished, phase
RECORDER_STATUS = "recorder/status"  # diagnostic_msgs/DiagnosticArray: ready once every topic is matched

USV_POSE = "usv/pose"  # geometry_msgs/PoseStamped, frame map
USV_TWIST = "usv/twist"  # geometry_msgs/TwistStamped, frame usv/base_link
USV_REF_POSE = "usv/reference/pose"  # LVS pose (x_sl, y_sl, psi_sl)
USV_REF_TWIST = "usv/reference/twist"  # LVS velocity (u_sl, 0, r_sl)
USV_CMD_RAW = "usv/cmd_raw"  # geometry_msgs/WrenchStamped: controller output (tau_u, tau_r)
USV_CMD = "usv/cmd"  # geometry_msgs/WrenchStamped: what the link delivers to the plant
# WrenchStamped in /usv/cmd's layout: each value's age [s] (steps since its packet was sent); published
# by a link with faults, and the plant (plant.command_ages) waits for it each step
USV_CMD_AGE = "usv/cmd_age"
USV_DISTURBANCE = "usv/disturbance"  # WrenchStamped: wave + wind loads the plant applied (body frame)
USV_ERRORS = (
    "usv/errors"  # geometry_msgs/Vector3Stamped: z_se [m] (eq 16), psi_se (eq 30), psi_s - psi_sl (eq 17) [rad]
)
USV_PATH = "usv/path"  # nav_msgs/Path: the ship's planned path (latched: transient local, published once)
GUIDANCE_MARKERS = "guidance/markers"  # visualization_msgs/MarkerArray: waypoints, separation window, detour (latched)

UAV_POSE = "uav/pose"  # geometry_msgs/PoseStamped, frame map (3D)
UAV_TWIST = "uav/twist"  # geometry_msgs/TwistStamped, frame uav/base_link
UAV_REF_POSE = "uav/reference/pose"  # LVA pose (x_al, y_al, z_al, psi_al)
UAV_REF_TWIST = "uav/reference/twist"  # LVA velocity in its own frame (u_al, 0, z_dot_al; r_al)
UAV_CMD_RAW = "uav/cmd_raw"  # geometry_msgs/WrenchStamped: F_f on force.z, torques on torque.x/y/z
UAV_CMD = "uav/cmd"
UAV_CMD_AGE = "uav/cmd_age"  # as usv/cmd_age, in /uav/cmd's layout
UAV_DISTURBANCE = "uav/disturbance"  # WrenchStamped: wind force on the UAV (map frame)

USV_FRAME = "usv/base_link"
UAV_FRAME = "uav/base_link"
LVA_FRAME = "uav/lva"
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
    USV_DISTURBANCE: "geometry_msgs/msg/WrenchStamped",
    USV_ERRORS: "geometry_msgs/msg/Vector3Stamped",
    USV_PATH: "nav_msgs/msg/Path",
    GUIDANCE_MARKERS: "visualization_msgs/msg/MarkerArray",
    GUIDANCE_STATUS: "diagnostic_msgs/msg/DiagnosticArray",
    DIAGNOSTICS: "diagnostic_msgs/msg/DiagnosticArray",
}


UAV_TOPICS = {
    UAV_POSE: "geometry_msgs/msg/PoseStamped",
    UAV_TWIST: "geometry_msgs/msg/TwistStamped",
    UAV_REF_POSE: "geometry_msgs/msg/PoseStamped",
    UAV_REF_TWIST: "geometry_msgs/msg/TwistStamped",
    UAV_CMD_RAW: "geometry_msgs/msg/WrenchStamped",
    UAV_CMD: "geometry_msgs/msg/WrenchStamped",
    UAV_DISTURBANCE: "geometry_msgs/msg/WrenchStamped",
}


# publishers per recorded topic (1 unless listed): the recorder is ready when all are matched;
# /diagnostics: plant, link, guidance, USV controller (+ UAV controller with the drone)
PUBLISHERS = {DIAGNOSTICS: 4}


def publisher_count(relative_topic: str, uav: bool) -> int:
    n = PUBLISHERS.get(relative_topic, 1)
    return n + 1 if uav and relative_topic == DIAGNOSTICS else n


def resolve(name: str, namespace: str = "") -> str:
    """Fully qualified name of a topic under a namespace ("" or "/ns")."""
    if name.startswith("/"):
        return name
    ns = namespace.rstrip("/")
    return f"{ns}/{name}" if ns else f"/{name}"


def recorded_topics(namespace: str = "", uav: bool = False) -> dict:
    """Absolute topic name -> type for the recorder."""
    names = dict(USV_TOPICS, **(UAV_TOPICS if uav else {}))
    return {resolve(k, namespace): v for k, v in names.items()}
