"""Quantizer-channel node: the communication link from the controllers to the plant.

Per channel (tau_u, tau_r) a link mode (eq (8) hysteresis quantizer, static
event trigger, or pass-through) turns /usv/cmd_raw into /usv/cmd, same stamp.
Transmissions (changes of the delivered value) are reported on /diagnostics.
"""
from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node

from usvuav_msgs_py import cdr
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py import qos, topics
from usvuav_msgs_py.ros_params import declare_validated
from usvuav_msgs_py.hygiene import Hygiene
from usvuav_msgs_py.runtime import main_for

import numpy as np

from .link_faults import FaultyChannel, LinkFaultParams
from .quantizer import make_link

USV_CHANNELS = ("tau_u", "tau_r")
UAV_CHANNELS = ("f_f", "tau_phi", "tau_theta", "tau_psi")


def channel_links(p: dict, channels) -> dict:
    """One link per channel from the parameters `<channel>.mode`, `.rho`, ..."""
    links = {}
    for ch in channels:
        c = {k.split(".", 1)[1]: v for k, v in p.items() if k.startswith(ch + ".")}
        links[ch] = make_link(c["mode"], c)
    return links


class QuantizerChannelNode(Node):
    def __init__(self, **kwargs):
        super().__init__("quantizer_channel", **kwargs)
        p = self.cfg = declare_validated(self, "quantizer_channel")
        self.links = channel_links(p, USV_CHANNELS + (UAV_CHANNELS if p["uav_enabled"] else ()))
        # the link's faults: one random stream per channel, spawned from the run's seed
        streams = np.random.SeedSequence([p["seed"], 2]).spawn(len(USV_CHANNELS) + len(UAV_CHANNELS))
        self.faults = {}
        for i, ch in enumerate(USV_CHANNELS + UAV_CHANNELS):
            fp = LinkFaultParams.from_config({k.split(".", 2)[2]: v for k, v in p.items()
                                              if k.startswith(("usv." if ch in USV_CHANNELS else "uav.") + "faults.")})
            if ch in self.links and fp.active:
                self.faults[ch] = FaultyChannel(fp, np.random.default_rng(streams[i]))
        self.dt_ns = int(round(p["control_period_s"] * cv.NS_PER_S))
        self.samples = 0
        self.hygiene = Hygiene(self.get_logger(), self.publish_diagnostics)
        self.next_t = {"usv": None, "uav": None}  # stamp each link expects next (None: not started)
        self.diag_every = max(1, int(round(p["diagnostics_period_s"] / p["control_period_s"])))
        self.pub_cmd = self.create_publisher(WrenchStamped, topics.USV_CMD, qos.LOOP)
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.LOOP)
        self.create_subscription(WrenchStamped, topics.USV_CMD_RAW, self.on_cmd_raw, qos.LOOP, raw=True)
        if p["uav_enabled"]:
            self.pub_uav_cmd = self.create_publisher(WrenchStamped, topics.UAV_CMD, qos.LOOP)
            self.create_subscription(WrenchStamped, topics.UAV_CMD_RAW, self.on_uav_cmd_raw, qos.LOOP, raw=True)
        self.last_t = 0
        self.finish_t = None  # stamp of the last step (the guidance says when the path is finished)
        self.create_subscription(DiagnosticArray, topics.GUIDANCE_STATUS, self.on_status, qos.LOOP, raw=True)

    def on_status(self, data: bytes) -> None:
        t, _, values = cdr.decode_diagnostics(data)
        if self.finish_t is None and values.get("finished") == "True":
            self.finish_t = t
            if self.last_t >= self.finish_t:
                # the status came after the last step's command (two writers, no order
                # between them): the final counts are complete now
                self.publish_diagnostics()

    def on_cmd_raw(self, data: bytes) -> None:
        msg = cdr.decode_vector6(data)
        tau_u, tau_r = cv.unpack_ship_wrench(msg)
        t = msg.t_ns
        if not self.hygiene.ok("usv command", (tau_u, tau_r), msg.frame, topics.USV_FRAME,
                               t, self.next_t["usv"]):
            return
        self.last_t = t
        self.next_t["usv"] = t + 1
        q_u = self._through("tau_u", t, self.links["tau_u"](tau_u))
        q_r = self._through("tau_r", t, self.links["tau_r"](tau_r))
        self.pub_cmd.publish(cv.ship_wrench(t, q_u, q_r, msg.frame))
        self.samples += 1
        if self.samples % self.diag_every == 0 or t == self.finish_t:
            self.publish_diagnostics()  # periodically, and the final counts at the last step

    def on_uav_cmd_raw(self, data: bytes) -> None:
        msg = cdr.decode_vector6(data)
        raw = cv.unpack_uav_wrench(msg)
        t = msg.t_ns
        if not self.hygiene.ok("uav command", raw, msg.frame, topics.UAV_FRAME, t, self.next_t["uav"]):
            return
        self.next_t["uav"] = t + 1
        q = [self._through(ch, t, self.links[ch](v)) for ch, v in zip(UAV_CHANNELS, raw)]
        self.pub_uav_cmd.publish(cv.uav_wrench(t, *q, msg.frame))
        if t == self.finish_t:
            self.publish_diagnostics()  # the final counts, the UAV's included

    def _through(self, ch: str, t: int, value: float) -> float:
        """What the actuator of ``ch`` holds after this step's packet went through the faulty link."""
        f = self.faults.get(ch)
        return value if f is None else f.send(t / cv.NS_PER_S, t // self.dt_ns, value)

    def publish_diagnostics(self) -> None:
        values = {"samples": self.samples, **self.hygiene.values()}
        for ch, link in self.links.items():
            values[f"transmissions_{ch}"] = link.transmissions
            stats = self.faults[ch].stats() if ch in self.faults else \
                {"delivered": self.samples, "dropped": 0, "late": 0, "outage_steps": 0}
            for k, v in stats.items():
                values[f"{k}_{ch}"] = v
        self.pub_diag.publish(cv.diagnostic_array(self.last_t, "quantizer_channel", values))


main = main_for(QuantizerChannelNode)

if __name__ == "__main__":
    main()
