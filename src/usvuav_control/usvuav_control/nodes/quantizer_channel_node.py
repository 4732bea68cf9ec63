"""Quantizer-channel node: the communication link from the controllers to the plant.

Per channel (tau_u, tau_r, and the drone's four) the link its ``<channel>.mode`` names (a
registered link: eq (8) hysteresis quantizer, static event trigger, pass-through, ...) turns
/usv/cmd_raw into /usv/cmd (and /uav/cmd_raw into /uav/cmd), same stamp, through the link's
faults. Transmissions (changes of the delivered value) are reported on /diagnostics. With a fault
on, each delivered command comes with its values' ages (/usv/cmd_age, /uav/cmd_age, same stamp and
layout: the seconds since each held value's packet was sent), which the plant's actuator
interfaces need (usvuav_sim.plant.command_policy); without, there are none and the plant waits
for none (plant.command_ages, set at load by ``params.link_faults_on``).
"""

from __future__ import annotations

import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node

from usvuav_msgs_py import cdr, qos, topics
from usvuav_msgs_py import conversions as cv
from usvuav_msgs_py.free_run import TimingStats
from usvuav_msgs_py.hygiene import Hygiene
from usvuav_msgs_py.params import link_faults_on
from usvuav_msgs_py.ros_params import declare_validated
from usvuav_msgs_py.runtime import main_for
from usvuav_msgs_py.schema import UAV_CHANNELS, USV_CHANNELS

from ..factories import channel_links
from ..links.faults import FaultyChannel, LinkFaultParams


class QuantizerChannelNode(Node):
    def __init__(self, **kwargs):
        super().__init__("quantizer_channel", **kwargs)
        p = self.cfg = declare_validated(self, "quantizer_channel")
        self.links = channel_links(p, USV_CHANNELS + (UAV_CHANNELS if p["uav_enabled"] else ()))
        # the link's faults: one random stream per channel, spawned from the run's seed
        streams = np.random.SeedSequence([p["seed"], 2]).spawn(len(USV_CHANNELS) + len(UAV_CHANNELS))
        self.faults = {}
        for i, ch in enumerate(USV_CHANNELS + UAV_CHANNELS):
            fp = LinkFaultParams.from_config(
                {
                    k.split(".", 2)[2]: v
                    for k, v in p.items()
                    if k.startswith(("usv." if ch in USV_CHANNELS else "uav.") + "faults.")
                }
            )
            if ch in self.links and fp.active:
                self.faults[ch] = FaultyChannel(fp, np.random.default_rng(streams[i]))
        self.dt_ns = int(round(p["control_period_s"] * cv.NS_PER_S))
        self.ages = link_faults_on(p)  # (the plant's command_ages is set from the same parameters)
        self.samples = 0  # commands through the ship's link
        self.uav_samples = 0
        self.hygiene = Hygiene(self.get_logger(), self.publish_diagnostics)
        # free run: the time each command takes through the link (it has no period of its own: it acts
        # on each command as it comes)
        self.timing = TimingStats(float("inf")) if p["free_run"] else None
        self.next_t = {"usv": None, "uav": None}  # stamp each link expects next (None: not started)
        self.diag_every = max(1, int(round(p["diagnostics_period_s"] / p["control_period_s"])))
        self.pub_cmd = self.create_publisher(WrenchStamped, topics.USV_CMD, qos.LOOP)
        if self.ages:
            self.pub_age = self.create_publisher(WrenchStamped, topics.USV_CMD_AGE, qos.LOOP)
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.LOOP)
        # (free run: a backlog behind a link that cannot keep up is dropped, not delivered late)
        qos_in = qos.LIVE if p["free_run"] else qos.LOOP
        self.create_subscription(WrenchStamped, topics.USV_CMD_RAW, self.on_cmd_raw, qos_in, raw=True)
        if p["uav_enabled"]:
            self.pub_uav_cmd = self.create_publisher(WrenchStamped, topics.UAV_CMD, qos.LOOP)
            if self.ages:
                self.pub_uav_age = self.create_publisher(WrenchStamped, topics.UAV_CMD_AGE, qos.LOOP)
            self.create_subscription(WrenchStamped, topics.UAV_CMD_RAW, self.on_uav_cmd_raw, qos_in, raw=True)
        self.last_t = 0
        self.active_links = ("usv", "uav") if p["uav_enabled"] else ("usv",)
        self.final_published = False
        self.pending = {}  # step stamp -> the counts of the links that have passed it (diagnostics steps)
        self.finish_t = None  # stamp of the last step (the guidance says when the path is finished)
        self.create_subscription(DiagnosticArray, topics.GUIDANCE_STATUS, self.on_status, qos.LOOP, raw=True)

    def on_status(self, data: bytes) -> None:
        t, _, values = cdr.decode_diagnostics(data)
        if self.finish_t is None and values.get("finished") == "True":
            self.finish_t = t
            # the status may come after the last step's commands (two writers, no order
            # between them): then the final counts are complete now
            self._final_counts()

    def on_cmd_raw(self, data: bytes) -> None:
        t0 = time.perf_counter()
        self._on_cmd_raw(data)
        if self.timing is not None:
            self.timing.add(time.perf_counter() - t0)

    def on_uav_cmd_raw(self, data: bytes) -> None:
        t0 = time.perf_counter()
        self._on_uav_cmd_raw(data)
        if self.timing is not None:
            self.timing.add(time.perf_counter() - t0)

    def _timing_values(self) -> dict:
        if self.timing is None:
            return {}
        return {k: v for k, v in self.timing.values().items() if k.startswith(("timing.compute_ms", "timing.ticks"))}

    def _on_cmd_raw(self, data: bytes) -> None:
        msg = cdr.decode_vector6(data)
        tau_u, tau_r = cv.unpack_ship_wrench(msg)
        t = msg.t_ns
        if not self.hygiene.ok("usv command", (tau_u, tau_r), msg.frame, topics.USV_FRAME, t, self.next_t["usv"]):
            return
        self.last_t = t
        self.next_t["usv"] = t + 1
        q_u = self._through("tau_u", t, self.links["tau_u"](tau_u))
        q_r = self._through("tau_r", t, self.links["tau_r"](tau_r))
        if self.ages:  # (first: the plant moves on once it holds the command)
            self.pub_age.publish(cv.ship_wrench(t, self._age("tau_u"), self._age("tau_r"), msg.frame))
        self.pub_cmd.publish(cv.ship_wrench(t, q_u, q_r, msg.frame))
        self.samples += 1
        self._step_counts("usv", t, USV_CHANNELS)
        self._final_counts()

    def _on_uav_cmd_raw(self, data: bytes) -> None:
        msg = cdr.decode_vector6(data)
        raw = cv.unpack_uav_wrench(msg)
        t = msg.t_ns
        if not self.hygiene.ok("uav command", raw, msg.frame, topics.UAV_FRAME, t, self.next_t["uav"]):
            return
        self.next_t["uav"] = t + 1
        q = [self._through(ch, t, self.links[ch](v)) for ch, v in zip(UAV_CHANNELS, raw)]
        if self.ages:
            self.pub_uav_age.publish(cv.uav_wrench(t, *(self._age(ch) for ch in UAV_CHANNELS), msg.frame))
        self.pub_uav_cmd.publish(cv.uav_wrench(t, *q, msg.frame))
        self.uav_samples += 1
        self._step_counts("uav", t, UAV_CHANNELS)
        self._final_counts()

    def _step_counts(self, link: str, t: int, channels) -> None:
        """Every diagnostics period: this link's counts through step ``t``, published once
        every link has passed that step, whatever order the controllers' commands came in."""
        if (t // self.dt_ns + 1) % self.diag_every:
            return
        part = self.pending.setdefault(t, {})
        part[link] = self._channel_values(channels)
        if link == "usv":
            part["head"] = {"samples": self.samples, **self.hygiene.values()}
        if all(k in part for k in self.active_links):
            del self.pending[t]
            values = {**part.pop("head"), **self._timing_values()}
            for k in self.active_links:
                values.update(part[k])
            self.pub_diag.publish(cv.diagnostic_array(t, "quantizer_channel", values))
        for old in [k for k in self.pending if k < t - 10 * self.dt_ns * self.diag_every]:
            del self.pending[old]  # a link that stopped (its controller died): forget its periods

    def _final_counts(self) -> None:
        """Publish the final counts once every link has passed the last step (once)."""
        f = self.finish_t
        if f is None or self.final_published:
            return
        if all(self.next_t[link] is not None and self.next_t[link] > f for link in self.active_links):
            self.final_published = True
            self.publish_diagnostics()

    def _through(self, ch: str, t: int, value: float) -> float:
        """What the actuator of ``ch`` holds after this step's packet went through the faulty link."""
        f = self.faults.get(ch)
        return value if f is None else f.send(t / cv.NS_PER_S, t // self.dt_ns, value)

    def _age(self, ch: str) -> float:
        """Seconds since the packet of the value ``ch``'s actuator holds was sent (0 without faults)."""
        f = self.faults.get(ch)
        return 0.0 if f is None else f.age_steps() * self.dt_ns / cv.NS_PER_S

    def _channel_values(self, channels) -> dict:
        values = {}
        for ch in channels:
            values[f"transmissions_{ch}"] = self.links[ch].transmissions
            n = self.samples if ch in USV_CHANNELS else self.uav_samples
            stats = (
                self.faults[ch].stats()
                if ch in self.faults
                else {"delivered": n, "dropped": 0, "stale_discarded": 0, "late": 0, "held_steps": 0, "outage_steps": 0}
            )
            for k, v in stats.items():
                values[f"{k}_{ch}"] = v
        return values

    def publish_diagnostics(self) -> None:
        """The counts now, every link's (on a rejected message, and the final counts)."""
        values = {
            "samples": self.samples,
            **self.hygiene.values(),
            **self._channel_values(self.links),
            **self._timing_values(),
        }
        self.pub_diag.publish(cv.diagnostic_array(self.last_t, "quantizer_channel", values))


main = main_for(QuantizerChannelNode)

if __name__ == "__main__":
    main()
