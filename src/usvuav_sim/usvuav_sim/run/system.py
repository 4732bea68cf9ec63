"""What every run shares, ROS-free: its configuration with every package's checks, its ROS domain,
its progress line and its summary (one copy each, for the launcher, the single-process mode,
campaigns, the benchmark and the closed loop). The nodes it starts: ``usvuav_sim.run.node_list``."""
from __future__ import annotations

import os
import sys
import time

from usvuav_guidance.checks import CHECKS
from usvuav_msgs_py.params import config_dir, load_config


def load_system_config(scenario: str | None = None, overrides: dict | None = None, extra_files=()) -> dict:
    """``params.load_config`` with the packages' own rules (the guidance's path geometry) and a build of
    every part the nodes build at their start (the ROS-free closed loop: the LVS and the LVA from the
    vehicles' start, the laws, the links, the plant): what every runner loads, so anything a node
    would refuse at its start stops the run before anything starts."""
    return load_config(scenario, overrides, extra_files, checks=CHECKS, start_check=build_parts)


def build_parts(cfg: dict) -> None:
    """Build the run's parts as the nodes do at their start (``closed_loop.ClosedLoop``); a
    ``closed_loop.StartError`` names the node that would fail."""
    from usvuav_sim.run.closed_loop import ClosedLoop

    ClosedLoop(cfg)


def pid_domain_id(jobs: int = 1) -> int:
    """A ROS domain derived from this process's pid, so that runs beside each other do not meet;
    the ``jobs`` ids from it on stay <= 200 (valid ids: 0..232)."""
    return 1 + os.getpid() % max(1, 200 - jobs)


def default_domain_id(jobs: int = 1) -> int:
    """$ROS_DOMAIN_ID, else :func:`pid_domain_id`."""
    env = os.environ.get("ROS_DOMAIN_ID")
    return int(env) if env else pid_domain_id(jobs)


def ros_env() -> dict:
    """The environment of a run's node processes: its domain, discovery on this host only, and the Fast DDS
    profile of config/dds/fastdds.xml (heartbeats every 0.1 s: a node stops within 0.5 s), unless the
    user set one of their own."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(default_domain_id())
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env.setdefault("FASTRTPS_DEFAULT_PROFILES_FILE", str(config_dir() / "dds" / "fastdds.xml"))
    env.setdefault("PYTHONUNBUFFERED", "1")
    return env


class ProgressLine:
    """``sim t = ... | path ... % | wall ... s`` on stderr: rewritten in place on a terminal, one line
    per tenth of the path otherwise (logs stay short)."""

    def __init__(self, quiet: bool = False):
        self.quiet = quiet
        self.tty = sys.stderr.isatty() and not quiet
        self.t0 = time.monotonic()
        self.last_decile = -1

    def __call__(self, sim_t: float, progress: float) -> None:
        if self.quiet:
            return
        line = f"sim t = {sim_t:7.1f} s | path {100 * progress:5.1f} % | wall {time.monotonic() - self.t0:6.1f} s"
        if self.tty:
            print("\r" + line, end="", file=sys.stderr, flush=True)
        elif int(10 * progress) > self.last_decile:
            self.last_decile = int(10 * progress)
            print(line, file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.tty:
            print(file=sys.stderr)


def print_summary(m: dict, run_dir) -> None:
    """The few lines a finished run prints (metrics.json has the rest)."""
    u = m.get("usv", {})
    print(f"run.sh: {'ABORTED: ' + m['reason'] if m['aborted'] else 'done'}: {m.get('steps', 0)} steps, "
          f"{m.get('sim_time_s', 0):.1f} s sim in {m['wall_time_s']:.1f} s wall", file=sys.stderr)
    if "bag_reindexed" in m:
        r = m["bag_reindexed"]
        reached = f" of the {r['run_reached_s']:.1f} s the run had reached" if "run_reached_s" in r else ""
        print(f"  the recorder did not close the bag: reindexed, {r['messages']} messages to t = {r['end_s']:.1f} s"
              f"{reached} recovered (usvuav-bag reindex)", file=sys.stderr)
    a = m.get("uav", {})
    if a:
        print(f"  UAV: MAE x_ae {a['mae_x_ae_m']:.3f} m, y_ae {a['mae_y_ae_m']:.3f} m, z_ae {a['mae_z_ae_m']:.3f} m, "
              f"psi_ae {a['mae_psi_ae_deg']:.2f} deg, max tilt {a['max_tilt_deg']:.1f} deg, "
              f"rendezvous distance {a['rendezvous_distance_m']:.2f} m, phases "
              + ", ".join(f"{k} {v:.1f} s" for k, v in a["phase_times_s"].items()), file=sys.stderr)
    if u:
        print(f"  USV: path_completed {u['path_completed']}, MAE z_se {u['mae_z_se_m']:.3f} m, "
              f"MAE psi_e {u['mae_psi_e_deg']:.3f} deg, MCI tau_u {u['mci_tau_u']:.4g} N, tau_r {u['mci_tau_r']:.4g} N m, "
              f"transmissions tau_u {u['transmissions_tau_u']} ({100 * u['transmission_fraction_tau_u']:.1f} %), "
              f"tau_r {u['transmissions_tau_r']} ({100 * u['transmission_fraction_tau_r']:.1f} %), "
              f"lost {u['lost_commands']}", file=sys.stderr)
    print(f"  bag: {run_dir / 'bag'}\n  metrics: {run_dir / 'metrics.json'}", file=sys.stderr)
