"""One factory per extension point, shared by the nodes and the ROS-free closed loop: the
implementation a configuration names, found in the registry and built from its parameters."""

from __future__ import annotations

from collections.abc import Mapping

from usvuav_msgs_py import registry
from usvuav_msgs_py.params import prefixed

from .interfaces import AircraftController, Link, ShipController


def ship_controller(params: Mapping) -> ShipController:
    """The ship law ``params["law"]`` of the usv_controller node's validated parameters."""
    return registry.load(registry.SHIP_CONTROLLER, params["law"]).from_params(params)


def aircraft_controller(params: Mapping) -> AircraftController:
    """The drone law ``params["law"]`` of the uav_controller node's validated parameters."""
    return registry.load(registry.AIRCRAFT_CONTROLLER, params["law"]).from_params(params)


def link(mode: str, params: Mapping) -> Link:
    """The link ``mode`` from one channel's parameters (without the ``<channel>.`` prefix)."""
    return registry.load(registry.LINK, mode).from_params(params)


def channel_links(params: Mapping, channels) -> dict:
    """{channel: its Link} from the quantizer_channel node's parameters ``<channel>.mode``, ``.rho``, ..."""
    return {ch: link(params[f"{ch}.mode"], prefixed(params, ch + ".")) for ch in channels}
