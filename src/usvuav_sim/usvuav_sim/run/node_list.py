"""The nodes of a run, in start order, with their modules (from the modules themselves) and classes."""

from __future__ import annotations

from usvuav_control.nodes import quantizer_channel_node, uav_controller_node, usv_controller_node
from usvuav_guidance import guidance_node
from usvuav_sim.nodes import foxglove_bridge_node, plant_node, recorder_node

# (node name, module, node class): the recorder first so it is listening before anything is published
NODES = [
    ("recorder", recorder_node.__name__, "RecorderNode"),
    ("foxglove_bridge", foxglove_bridge_node.__name__, "FoxgloveBridgeNode"),
    ("guidance", guidance_node.__name__, "GuidanceNode"),
    ("usv_controller", usv_controller_node.__name__, "UsvControllerNode"),
    ("uav_controller", uav_controller_node.__name__, "UavControllerNode"),
    ("quantizer_channel", quantizer_channel_node.__name__, "QuantizerChannelNode"),
    ("plant", plant_node.__name__, "PlantNode"),
]
MODULES = {n: m for n, m, _ in NODES}
NODE_CLASSES = {n: c for n, _, c in NODES}


def nodes_for(cfg: dict) -> list:
    """(name, module) of the nodes a configuration needs (the UAV controller only with the UAV,
    the Foxglove bridge only when enabled)."""
    skip = {"uav_controller"} if not cfg["plant"]["uav_enabled"] else set()
    if not cfg.get("foxglove_bridge", {}).get("enabled", False):
        skip.add("foxglove_bridge")
    return [(n, m) for n, m, _ in NODES if n not in skip]
