"""What every run shares, ROS-free: its configuration with every package's checks, its ROS domain,
its progress line and its summary (one copy each, for the launcher, the single-process mode,
campaigns, the benchmark and the closed loop). The nodes it starts: ``usvuav_sim.run.node_list``."""

from __future__ import annotations

import fcntl
import math
import os
import sys
import tempfile
import time
from pathlib import Path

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


_CLAIMED: dict = {}  # domain id -> the lock file this process holds on it (until it ends)


def _lock_path(d: int) -> Path:
    return Path(tempfile.gettempdir()) / f"usvuav-ros-domain-{d}.lock"


def hold_domain(d: int) -> bool:
    """Take this host's lock on ROS domain ``d`` for the rest of this process (a lock file in the
    system's temp folder, flock: gone with the process, however it ends); False when another
    process holds it."""
    if d in _CLAIMED:
        return True
    try:
        fd = os.open(_lock_path(d), os.O_RDWR | os.O_CREAT, 0o666)
    except OSError:  # another user's file we may not open: that domain is taken
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:  # held by another process
        os.close(fd)
        return False
    except OSError:  # a temp folder without locks (ENOLCK, EOPNOTSUPP): unguarded, as before locks
        os.close(fd)
        _CLAIMED[d] = None
        return True
    _CLAIMED[d] = fd
    return True


def domain_free(d: int) -> bool:
    """Whether no process on this host holds domain ``d`` now (a probe: the lock is let go at once)."""
    if d in _CLAIMED:
        return False
    try:
        fd = os.open(_lock_path(d), os.O_RDWR | os.O_CREAT, 0o666)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return True
    except BlockingIOError:
        return False
    except OSError:  # no locks in this temp folder: nothing to go by
        return True
    finally:
        os.close(fd)  # (closing lets the lock go)


def claim_domain(base: int) -> int:
    """This process's ROS domain: the first id in 1..200 from ``base`` that no other usvuav process
    on this host holds (:func:`hold_domain`), held until this process ends. Every run takes its
    domain this way (run.sh, single-process runs, campaign workers), so a campaign's workers and
    a run beside them never share one."""
    for i in range(200):
        d = 1 + (base - 1 + i) % 200  # (never 0: the default domain, where a replay publishes)
        if hold_domain(d):
            return d
    raise RuntimeError("no free ROS domain id on this host (1..200 all held)")


def default_domain_id(jobs: int = 1) -> int:
    """$ROS_DOMAIN_ID (held for this process too, when free: a campaign's workers then keep out of
    it), else the first free domain from :func:`pid_domain_id` (:func:`claim_domain`)."""
    env = os.environ.get("ROS_DOMAIN_ID")
    if env:
        hold_domain(int(env))
        return int(env)
    return claim_domain(pid_domain_id(jobs))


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


def _n(x, spec: str) -> str:
    """``x`` formatted by ``spec``, or n/a where the run had no sample for it (NaN, None)."""
    return format(x, spec) if isinstance(x, (int, float)) and math.isfinite(x) else "n/a"


def print_summary(m: dict, run_dir) -> None:
    """The few lines a finished run prints (metrics.json has the rest)."""
    u = m.get("usv", {})
    print(
        f"run.sh: {'ABORTED: ' + m['reason'] if m['aborted'] else 'done'}: {m.get('steps', 0)} steps, "
        f"{m.get('sim_time_s', 0):.1f} s sim in {m['wall_time_s']:.1f} s wall",
        file=sys.stderr,
    )
    if "bag_reindexed" in m:
        r = m["bag_reindexed"]
        reached = f" of the {r['run_reached_s']:.1f} s the run had reached" if "run_reached_s" in r else ""
        print(
            f"  the recorder did not close the bag: reindexed, {r['messages']} messages to t = {r['end_s']:.1f} s"
            f"{reached} recovered (usvuav-bag reindex)",
            file=sys.stderr,
        )
    a = m.get("uav", {})
    if a:
        print(
            f"  UAV: MAE x_ae {_n(a['mae_x_ae_m'], '.3f')} m, y_ae {_n(a['mae_y_ae_m'], '.3f')} m, "
            f"z_ae {_n(a['mae_z_ae_m'], '.3f')} m, psi_ae {_n(a['mae_psi_ae_deg'], '.2f')} deg, "
            f"max tilt {_n(a['max_tilt_deg'], '.1f')} deg, "
            f"rendezvous distance {_n(a['rendezvous_distance_m'], '.2f')} m, phases "
            + ", ".join(f"{k} {_n(v, '.1f')} s" for k, v in a["phase_times_s"].items()),
            file=sys.stderr,
        )
    if u:
        print(
            f"  USV: path_completed {u['path_completed']}, MAE z_se {_n(u['mae_z_se_m'], '.3f')} m, "
            f"MAE psi_e {_n(u['mae_psi_e_deg'], '.3f')} deg, MCI tau_u {_n(u['mci_tau_u'], '.4g')} N, "
            f"tau_r {_n(u['mci_tau_r'], '.4g')} N m, "
            f"transmissions tau_u {u['transmissions_tau_u']} ({_n(100 * u['transmission_fraction_tau_u'], '.1f')} %), "
            f"tau_r {u['transmissions_tau_r']} ({_n(100 * u['transmission_fraction_tau_r'], '.1f')} %), "
            f"lost {u['lost_commands']}",
            file=sys.stderr,
        )
    print(f"  bag: {run_dir / 'bag'}\n  metrics: {run_dir / 'metrics.json'}", file=sys.stderr)
