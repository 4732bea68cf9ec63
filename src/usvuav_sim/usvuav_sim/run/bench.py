"""`scripts/bench.sh`: how fast the closed loop runs, beside the ROS floor. Numbers only.

Measurements, each in processes of its own (so their memory and CPU can be told apart):

floor
    A bare ring of 3 processes, one node each (ring0 -> ring1 -> ring2 -> ring0), as many
    as the hops on the loop's critical path per step (plant -> usv_controller ->
    quantizer_channel -> plant; the guidance runs one step ahead, off that path). One
    rosgraph_msgs/Clock (8-byte payload) per hop, QoS usvuav_msgs_py.qos.LOOP,
    EventsExecutor spin_once, a callback that only republishes. steps/s = ring round
    trips per second after a warm-up. Repeated (median reported, min and max beside),
    and once more with the 3 nodes in one process on one executor (``one_process``).
floor_graph
    The floor of the full system: the same six processes with the same topics, types, QoS,
    message sizes and publications and deliveries per step, in lock-step, with callbacks that only
    forward bytes (:mod:`usvuav_sim.run.floor_graph`: the graph traced from the real nodes).
    steps/s over the timed steps; repeated 5 times; CPU per process over the timed part,
    printed beside the full system's (the difference is the price of our own code there). When
    the full system is measured too, each floor-graph run is followed by a full-system run capped at
    as many steps (``pair_ratios``; timed over all its steps, the first 200 included, while the floor
    graph times the 3000 after its 200; a scenario that ends sooner, as ship_short does at 832,
    ends sooner): ``full_system_over_floor_graph`` is the median of the pairs (the lower middle
    one of an even count), the two blocks' ratio beside it as ``..._blocks``. Before each run, the
    floor graph runs twice more: with the cores' arithmetic (each node burns the CPU microseconds a
    step the ``cores`` measurement, made first, gives its models and laws):
    ``floor_graph_with_cores_over_floor_graph``, the ratio the full system would reach if our code
    around the cores cost nothing (its ceiling); and as the bare nodes (``floor_graph --io``: that
    arithmetic and every message decoded, encoded, recorded as ours do):
    ``bare_nodes_over_floor_graph``, and ``full_system_over_bare_nodes`` repeat by repeat (the
    price of the rest of our code). ``ratio_intervals``: each median's distribution-free interval.
full_system
    The launcher (what scripts/run.sh execs) with every node in its own process,
    lock-step, recording on. steps/s over the lock-step part only: from the plant log's
    "starting lock-step" line to its "run ends" line (rclpy log stamps).
viz
    The same with ``--viz`` (the Foxglove bridge node) and a Foxglove WebSocket viewer
    (`usvuav_sim.viz.viewer`, in a thread of the bench) subscribed to every topic and
    reading the whole run: ``viz_over_full_system`` in ``ratios`` is what watching costs.
single_process
    The same run with every node in one process on one executor
    (``python -m usvuav_sim.run.single_process``), timed by the same two plant log lines.
cores
    The ROS-free cores in a plain Python loop: LVS (+ LVA), both controllers, the
    quantizers, ship and quadrotor models, waves and wind; no messages, no rclpy.
campaign
    One small campaign (20 ship_short runs, ``--quick`` 4 of 100 steps) on a LocalCluster of 1,
    then of 2 workers (:mod:`usvuav_sim.run.bench_campaign`), the pair 5 times in turn (``--quick``
    once; the median pair's ratio is reported): runs per minute, their ratio, the
    scheduler's cost per task from no-op tasks on the same cluster, and from those the wall time
    of 10,000 runs on 10 hosts x 8 cores.

Scenarios: floor_graph, full_system, single_process and cores run the default mission (``--quick``:
ship_short); the floor is repeated 3 times and the floor graph 5 times, 3000 steps each (``--quick``
once, 1000 steps).

Memory: VmHWM of each process (the high-water mark only grows, so the last 0.25 s sample
is the peak), and the largest VmRSS sampled during the lock-step part (without what the
launcher or single_process does after the run: metrics from the bag, the report). CPU:
utime + stime per process and per thread (Fast DDS threads vs the Python main thread),
over the lock-step part. "other load" is the CPU that processes outside the measurement
used meanwhile, in cores: on a shared 2-core machine it is the first thing to look at.
The bag size is per sim minute. Writes bench.json.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

RING_SIZE = 3  # hops per step on the loop's critical path
BLOCKS = ("floor", "floor_graph", "full_system", "viz", "single_process", "cores", "campaign")
CLK_TCK = os.sysconf("SC_CLK_TCK")

_MODULE = __spec__.name  # this module's dotted name, also when run with -m (then __name__ is __main__)
_FLOOR_GRAPH = "usvuav_sim.run.floor_graph"
_BENCH_CAMPAIGN = "usvuav_sim.run.bench_campaign"


# ============================================================ /proc sampling

def _read(path: str) -> str:
    try:
        with open(path) as f:
            return f.read()
    except OSError:
        return ""


def _stat_fields(text: str) -> list:
    """Fields of /proc/<pid>/stat after the comm (which may hold spaces and parentheses)."""
    return text[text.rfind(")") + 2:].split() if text else []


def _label(pid: int) -> str:
    from usvuav_sim.run.node_list import MODULES

    argv = _read(f"/proc/{pid}/cmdline").split("\0")
    modules = {m: n for n, m in MODULES.items()}
    if "-m" in argv:
        i = argv.index("-m")
        mod = argv[i + 1] if i + 1 < len(argv) else ""
        if mod == "cProfile" and "-m" in argv[i + 1:]:  # profiled: the module after cProfile's -m
            j = argv.index("-m", i + 1)
            mod = argv[j + 1] if j + 1 < len(argv) else ""
        if mod in modules:
            return modules[mod]
        if mod == _FLOOR_GRAPH:
            return "graph_" + argv[argv.index("--node") + 1] if "--node" in argv else "graph_trace"
        if mod == _MODULE:
            if "--ring-node" in argv:
                return "ring" + argv[argv.index("--ring-node") + 1]
            return "ring_one_process" if "--ring-inprocess" in argv else "cores"
        return mod.rsplit(".", 1)[-1] or "python"
    if len(argv) > 2 and argv[1] == "-c" and "spawn_main" in argv[2]:
        return "mp_child"  # a multiprocessing child: a Dask worker, a bag writer
    if argv and Path(argv[0]).name.startswith("python") and len(argv) > 1 and argv[1]:
        return Path(argv[1]).name  # a script, e.g. the launcher's `fastdds shm clean`
    return Path(argv[0]).name if argv and argv[0] else f"pid{pid}"


class ProcSampler(threading.Thread):
    """Samples a process tree: peak RSS (VmHWM), CPU time per process and per thread."""

    def __init__(self, root_pids, interval: float = 0.25):
        super().__init__(daemon=True)
        self.roots = [root_pids] if isinstance(root_pids, int) else list(root_pids)
        self.interval = interval
        self.procs: dict = {}  # pid -> {label, hwm_kb, cpu_ticks, threads: {tid: (comm, ticks)}}
        self.timeline: list = []  # (unix time, {pid: (cpu ticks, main-thread ticks)}, machine busy ticks)
        self._stop_evt = threading.Event()

    def _tree(self) -> list:
        children: dict = {}
        for d in os.listdir("/proc"):
            if d.isdigit():
                f = _stat_fields(_read(f"/proc/{d}/stat"))
                if len(f) > 1:
                    children.setdefault(int(f[1]), []).append(int(d))
        out, todo = [], list(self.roots)
        while todo:
            p = todo.pop()
            out.append(p)
            todo.extend(children.get(p, []))
        return out

    def sample(self) -> None:
        now = time.time()
        snap = {}
        for pid in self._tree():
            status = _read(f"/proc/{pid}/status")
            m = re.search(r"^VmHWM:\s+(\d+) kB", status, re.M)
            rss = re.search(r"^VmRSS:\s+(\d+) kB", status, re.M)
            f = _stat_fields(_read(f"/proc/{pid}/stat"))
            if not m or len(f) < 13:
                continue
            rec = self.procs.get(pid)
            cmdline = _read(f"/proc/{pid}/cmdline")
            if rec is None:
                rec = self.procs[pid] = {"label": _label(pid), "cmdline": cmdline, "hwm_kb": 0, "cpu_ticks": 0,
                                         "threads": {}}
            elif cmdline != rec["cmdline"]:  # first seen between fork and exec (its parent's cmdline), or re-exec
                rec["label"], rec["cmdline"] = _label(pid), cmdline
            rec["hwm_kb"] = max(rec["hwm_kb"], int(m.group(1)))
            rec["cpu_ticks"] = max(rec["cpu_ticks"], int(f[11]) + int(f[12]))
            try:
                tids = os.listdir(f"/proc/{pid}/task")
            except OSError:
                tids = []
            for tid in tids:
                t = _read(f"/proc/{pid}/task/{tid}/stat")
                tf = _stat_fields(t)
                if len(tf) < 13:
                    continue
                comm = t[t.find("(") + 1:t.rfind(")")]
                prev = rec["threads"].get(tid, (comm, 0))[1]
                rec["threads"][tid] = (comm, max(prev, int(tf[11]) + int(tf[12])))
            snap[pid] = (rec["cpu_ticks"], rec["threads"].get(str(pid), ("", 0))[1], int(rss.group(1)) if rss else 0)
        self.timeline.append((now, snap, machine_busy_ticks()))

    def run(self) -> None:
        while not self._stop_evt.wait(self.interval):
            self.sample()

    def stop(self) -> None:
        self._stop_evt.set()
        self.join(timeout=5)

    def window(self, t0: float, t1: float) -> dict:
        """CPU seconds per process label between unix times t0 and t1 (nearest samples outside
        the window), the cores they kept busy, and the cores every other process on the
        machine kept busy meanwhile (load that is not ours)."""
        before = [e for e in self.timeline if e[0] <= t0] or self.timeline[:1]
        after = [e for e in self.timeline if e[0] >= t1] or self.timeline[-1:]
        if not before or not after:
            return {}
        (ta, a, busy_a), (tb, _, busy_b) = before[-1], after[0]
        span = max(tb - ta, 1e-9)
        inside = [e[1] for e in self.timeline if ta <= e[0] <= tb]
        last = {}  # pid -> its last snapshot in the window (a process that exited is in no later one)
        for sn in inside:
            last.update(sn)
        out, total = {}, 0.0
        for pid, (tk, main, _) in last.items():
            tk0, main0, _ = a.get(pid, (0, 0, 0))  # a process started in the window started from 0
            label = self.procs[pid]["label"]
            out[label] = {"cpu_s": round((tk - tk0) / CLK_TCK, 2),
                          "main_thread_cpu_s": round((main - main0) / CLK_TCK, 2),
                          "peak_rss_mb": round(max(sn.get(pid, (0, 0, 0))[2] for sn in inside) / 1024, 1)}
            total += (tk - tk0) / CLK_TCK
        return {"span_s": round(span, 2), "processes": out, "cores_busy": round(total / span, 2),
                "other_load_cores": round(max(0.0, (busy_b - busy_a) / CLK_TCK - total) / span, 2)}

    def summary(self, steps: int | None = None) -> dict:
        """{label: {peak_rss_mb, cpu_s, cpu_ms_per_step, main_thread_cpu_s, other_threads_cpu_s, threads}}"""
        out = {}
        for pid, r in sorted(self.procs.items()):
            label = r["label"]
            while label in out:
                label += "'"
            main = sum(tk for tid, (c, tk) in r["threads"].items() if int(tid) == pid) / CLK_TCK
            groups: dict = {}
            for tid, (comm, tk) in r["threads"].items():
                key = "main" if int(tid) == pid else re.sub(r"[\d.]+$", "", comm) or comm
                groups[key] = groups.get(key, 0.0) + tk / CLK_TCK
            cpu = r["cpu_ticks"] / CLK_TCK
            out[label] = {
                "pid": pid, "peak_rss_mb": round(r["hwm_kb"] / 1024, 1), "cpu_s": round(cpu, 2),
                "main_thread_cpu_s": round(main, 2), "other_threads_cpu_s": round(max(0.0, cpu - main), 2),
                "threads_cpu_s": {k: round(v, 2) for k, v in sorted(groups.items(), key=lambda kv: -kv[1]) if v > 0},
            }
            if steps:
                out[label]["cpu_ms_per_step"] = round(1000 * cpu / steps, 3)
        return out


def machine_busy_ticks() -> int:
    """Non-idle CPU ticks of the whole machine since boot (/proc/stat)."""
    f = _read("/proc/stat").split("\n", 1)[0].split()[1:]
    v = [int(x) for x in f] + [0] * 7
    return v[0] + v[1] + v[2] + v[5] + v[6]  # user nice system irq softirq (guest is in user; not steal)


def run_tree(cmd: list, env: dict, timeout: float, stdout=None, stderr=None, interval: float = 0.25) -> dict:
    """Run ``cmd`` in a new session, sample its process tree, bound its wall time.

    Returns {returncode, wall_s, sampler, rusage (of the direct child, exact)}."""
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, env=env, stdout=stdout, stderr=stderr, start_new_session=True)
    s = ProcSampler(p.pid, interval)
    s.sample()
    s.start()
    rc, ru = None, None
    try:
        deadline = t0 + timeout
        stage = 0
        while True:
            pid, status, ru_ = os.wait4(p.pid, os.WNOHANG)
            if pid == p.pid:
                rc, ru = os.waitstatus_to_exitcode(status), ru_
                p.returncode = rc
                break
            now = time.monotonic()
            if now > deadline and stage == 0:  # over time: stop it the way Ctrl-C would, then kill
                print(f"bench: {cmd[2:4]} over {timeout:g} s: stopping it", file=sys.stderr)
                os.killpg(p.pid, signal.SIGINT)
                deadline, stage = now + 30.0, 1
            elif now > deadline and stage == 1:
                os.killpg(p.pid, signal.SIGKILL)
                deadline, stage = now + 1e9, 2
            time.sleep(0.05)
    except KeyboardInterrupt:
        os.killpg(p.pid, signal.SIGINT)
        p.wait(timeout=30)
        raise
    finally:
        s.stop()
    whole = s.window(s.timeline[0][0], s.timeline[-1][0]) if s.timeline else {}
    return {"returncode": rc, "wall_s": time.monotonic() - t0, "sampler": s, "rusage": ru,
            "other_load_cores": whole.get("other_load_cores")}


# ============================================================ floor: a bare ring

def _ring_starter(st: dict, steps: int, warmup: int, publish):
    """Node 0's callback: time round trips warmup..steps, start the next one with ``publish``."""
    from rosgraph_msgs.msg import Clock

    def cb(msg):
        k = msg.clock.sec
        if k == warmup:
            st["t0"] = time.perf_counter()
        if k >= steps:
            st["t1"], st["done"] = time.perf_counter(), True
            return
        out = Clock()
        out.clock.sec = k + 1
        publish(out)
    return cb


def _ring_result(st: dict, steps: int, warmup: int) -> dict:
    ok = st["t0"] is not None and st["t1"] is not None
    n = steps - warmup
    return {"steps": n, "time_s": st["t1"] - st["t0"] if ok else None,
            "steps_per_s": n / (st["t1"] - st["t0"]) if ok else None}


def ring_node(index: int, size: int, steps: int, warmup: int, timeout: float) -> int:
    """One node of the ring (own process): forward each Clock to the next node; node 0
    starts the ring, times round trips warmup..steps and prints a JSON line."""
    import rclpy
    from rosgraph_msgs.msg import Clock
    from rclpy.signals import SignalHandlerOptions

    from usvuav_msgs_py import qos
    from usvuav_msgs_py.runtime import make_executor

    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(f"bench_ring{index}")
    pub = node.create_publisher(Clock, f"bench_ring/hop{index}", qos.LOOP)
    st = {"done": False, "t0": None, "t1": None}

    if index == 0:
        cb = _ring_starter(st, steps, warmup, pub.publish)
    else:
        def cb(msg):
            pub.publish(msg)
            if msg.clock.sec >= steps:
                st["done"] = True

    sub = node.create_subscription(Clock, f"bench_ring/hop{(index - 1) % size}", cb, qos.LOOP)
    ex = make_executor()
    ex.add_node(node)
    t_start = time.monotonic()
    deadline = t_start + timeout
    code = 0
    try:
        if index == 0:  # every ring node up and our two ends matched, then let discovery settle
            names = {f"bench_ring{i}" for i in range(size)}
            while time.monotonic() < deadline and not (
                    names <= set(node.get_node_names()) and pub.get_subscription_count() >= 1
                    and sub.get_publisher_count() >= 1):
                ex.spin_once(timeout_sec=0.05)
            t_settle = time.monotonic() + 0.5
            while time.monotonic() < t_settle:
                ex.spin_once(timeout_sec=0.05)
            t_ready = time.monotonic()
            pub.publish(Clock())
        while not st["done"] and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.1)
        if index == 0:
            res = _ring_result(st, steps, warmup)
            print(json.dumps({**res, "startup_s": t_ready - t_start}), flush=True)
            code = 0 if res["time_s"] is not None else 1
        else:  # let the last forward go out before the participant goes
            t_end = time.monotonic() + 0.3
            while time.monotonic() < t_end:
                ex.spin_once(timeout_sec=0.05)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return code


def ring_inprocess(size: int, steps: int, warmup: int, timeout: float) -> int:
    """The same ring with its nodes in one process, one Context, one EventsExecutor."""
    import rclpy
    from rosgraph_msgs.msg import Clock
    from rclpy.signals import SignalHandlerOptions

    from usvuav_msgs_py import qos
    from usvuav_msgs_py.runtime import make_executor

    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    nodes = [rclpy.create_node(f"bench_ring{i}") for i in range(size)]
    pubs = [n.create_publisher(Clock, f"bench_ring/hop{i}", qos.LOOP) for i, n in enumerate(nodes)]
    st = {"done": False, "t0": None, "t1": None}

    first = _ring_starter(st, steps, warmup, pubs[0].publish)

    def forward(i):
        return lambda msg: pubs[i].publish(msg)

    subs = [n.create_subscription(Clock, f"bench_ring/hop{(i - 1) % size}", first if i == 0 else forward(i), qos.LOOP)
            for i, n in enumerate(nodes)]
    ex = make_executor()
    for n in nodes:
        ex.add_node(n)
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline and not (all(p.get_subscription_count() >= 1 for p in pubs)
                                                   and all(s.get_publisher_count() >= 1 for s in subs)):
            ex.spin_once(timeout_sec=0.05)
        t_settle = time.monotonic() + 0.3
        while time.monotonic() < t_settle:
            ex.spin_once(timeout_sec=0.05)
        pubs[0].publish(Clock())
        while not st["done"] and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.1)
        res = _ring_result(st, steps, warmup)
        print(json.dumps(res), flush=True)
        return 0 if res["time_s"] is not None else 1
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown()


# ============================================================ the ROS-free cores

def run_cores(cfg: dict, wall_limit_s: float = 600.0) -> dict:
    """The ROS-free closed loop (:mod:`usvuav_sim.run.closed_loop`), timed per part, not recorded."""
    from usvuav_sim.run.closed_loop import ClosedLoop

    t_build = time.perf_counter()
    loop = ClosedLoop(cfg)
    t_build = time.perf_counter() - t_build
    parts = {}
    t0 = time.perf_counter()
    steps = loop.run(record=False, wall_limit_s=wall_limit_s, parts=parts)
    wall = time.perf_counter() - t0
    k = steps - 1
    if loop.uav is None:
        del parts["uav_controller"], parts["uav_model"]
    return {"steps": steps, "sim_time_s": k * loop.dt, "lockstep_s": wall, "steps_per_s": steps / wall,
            "sim_time_factor": k * loop.dt / wall, "finished": loop.finished, "build_s": t_build,
            "us_per_step": {n: round(1e6 * v / steps, 1) for n, v in parts.items()},
            "rclpy_imported": "rclpy" in sys.modules}


# ============================================================ the measurements

def _env(domain: int) -> dict:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), PYTHONUNBUFFERED="1")
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return env


def _py(module: str, profile_to: Path | None = None) -> list:
    if profile_to is not None:
        return [sys.executable, "-m", "cProfile", "-o", str(profile_to), "-m", module]
    return [sys.executable, "-m", module]


def measure_floor(domain: int, steps: int, warmup: int, repeats: int, work: Path) -> dict:
    runs, procs, other = [], {}, []
    for rep in range(repeats):
        ps = []
        out_f = work / f"ring{rep}.json"
        with open(out_f, "w") as out:
            for i in range(RING_SIZE):
                cmd = _py(_MODULE) + ["--ring-node", str(i), "--ring-size", str(RING_SIZE),
                                                 "--steps", str(steps), "--warmup", str(warmup)]
                ps.append(subprocess.Popen(cmd, env=_env(domain), stdout=out if i == 0 else subprocess.DEVNULL,
                                           start_new_session=True))
            s = ProcSampler([p.pid for p in ps])
            s.sample()
            s.start()
            for p in ps:
                try:
                    p.wait(timeout=90)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()
            s.stop()
        line = out_f.read_text().strip().splitlines()
        r = json.loads(line[-1]) if line else {"steps_per_s": None}
        runs.append(r)
        other.append(s.window(s.timeline[0][0], s.timeline[-1][0]).get("other_load_cores"))
        if rep == 0:
            procs = s.summary(steps + warmup)
    rates = [r["steps_per_s"] for r in runs if r.get("steps_per_s")]
    cmd = _py(_MODULE) + ["--ring-inprocess", "--ring-size", str(RING_SIZE), "--steps", str(steps),
                                     "--warmup", str(warmup)]
    res = _run_json(cmd, domain + 1, work / "ring_ip.json", 90)
    return {
        "ring": f"{RING_SIZE} processes ring0 -> ring1 -> ring2 -> ring0, one node each, one rosgraph_msgs/Clock "
                "per hop, QoS usvuav_msgs_py.qos.LOOP, EventsExecutor spin_once, callback republishes",
        "steps_per_s": statistics.median(rates) if rates else None,
        "steps_per_s_min": min(rates) if rates else None, "steps_per_s_max": max(rates) if rates else None,
        "repeats": repeats, "steps": steps, "warmup_steps": warmup,
        "hop_us": 1e6 / statistics.median(rates) / RING_SIZE if rates else None,
        "processes": procs, "other_load_cores": max((o for o in other if o is not None), default=None),
        "one_process": {"ring": f"the same {RING_SIZE} nodes in one process, one EventsExecutor",
                        "steps_per_s": res["json"].get("steps_per_s"),
                        "peak_rss_mb": res["processes"].get("ring_one_process", {}).get("peak_rss_mb"),
                        "other_load_cores": res["other_load_cores"]},
    }


def _run_json(cmd, domain, out_path: Path, timeout) -> dict:
    with open(out_path, "w") as out:
        r = run_tree(cmd, _env(domain), timeout, stdout=out)
    lines = out_path.read_text().strip().splitlines()
    js = json.loads(lines[-1]) if lines and r["returncode"] == 0 else {}
    procs = r["sampler"].summary(js.get("steps"))
    ru = r["rusage"]
    if ru is not None and procs:  # the direct child: exact numbers from wait4
        first = next(iter(procs.values()))
        first["peak_rss_mb"] = round(max(first["peak_rss_mb"], ru.ru_maxrss / 1024), 1)
        first["cpu_s"] = round(max(first["cpu_s"], ru.ru_utime + ru.ru_stime), 2)
    return {"json": js, "processes": procs, "returncode": r["returncode"], "wall_s": r["wall_s"],
            "other_load_cores": r["other_load_cores"]}


_LOG_STAMP = re.compile(r"\[(\d+\.\d+)\] \[plant\]: (.*)")


def plant_log(log: Path) -> tuple[float | None, float | None, int | None]:
    """(start stamp, end stamp, steps) from the plant's "starting lock-step" and
    "run ends ... after N steps" log lines."""
    t_start = t_end = steps = None
    for line in log.read_text(errors="replace").splitlines():
        m = _LOG_STAMP.search(line)
        if not m:
            continue
        if "all nodes up, starting" in m.group(2):
            t_start = float(m.group(1))
        elif m.group(2).startswith("run ends"):
            t_end = float(m.group(1))
            n = re.search(r"after (\d+) steps", m.group(2))
            steps = int(n.group(1)) if n else None
    return t_start, t_end, steps


def _bag_mb(run_dir: Path) -> float:
    return sum(f.stat().st_size for f in (run_dir / "bag").rglob("*") if f.is_file()) / 2**20


def _run_block(m: dict, steps: int, lockstep: float | None, run_dir: Path, procs: dict,
               plant_steps: int | None = None) -> dict:
    """steps: what the plant ran (its log), else what the bag holds; the bag's count beside it."""
    sim = m.get("sim_time_s", 0.0)
    bag = _bag_mb(run_dir) if (run_dir / "bag").exists() else 0.0
    bag_steps = m.get("steps", 0)
    steps = plant_steps or steps
    return {
        "steps": steps, "bag_steps": bag_steps, "bag_complete": bag_steps == steps,
        "sim_time_s": sim, "lockstep_s": lockstep,
        "steps_per_s": steps / lockstep if lockstep else None,
        "sim_time_factor": sim / lockstep if lockstep else None,
        "wall_time_s": m.get("wall_time_s"),
        "startup_and_shutdown_s": m["wall_time_s"] - lockstep if lockstep and "wall_time_s" in m else None,
        "aborted": m.get("aborted"), "reason": m.get("reason"),
        "lost_commands": m.get("usv", {}).get("lost_commands"),
        "bag_mb": round(bag, 2), "bag_mb_per_sim_min": round(bag / (sim / 60), 3) if sim else None,
        "peak_rss_mb_max": max((p["peak_rss_mb"] for p in procs.values()), default=None),
        "peak_rss_mb_sum": round(sum(p["peak_rss_mb"] for p in procs.values()), 1),
        "cpu_s_sum": round(sum(p["cpu_s"] for p in procs.values()), 2),
        "processes": procs,
    }


def measure_full_system(scenario: str, seed, domain: int, work: Path, timeout: float, viz: bool = False) -> dict:
    """The full system as run.sh runs it; ``viz``: with ``--viz`` and a Foxglove viewer
    (`usvuav_sim.viz.viewer`) subscribed to every topic and reading throughout."""
    name = "viz" if viz else "full_system"
    run_dir = work / name
    from usvuav_sim.run import launcher

    cmd = _py(launcher.__name__) + ["--scenario", scenario, "--out", str(run_dir), "--quiet"]
    cmd += ["--seed", str(seed)] if seed is not None else []
    viewer = None
    if viz:
        from usvuav_sim.viz.bridge import check_viz_address
        from usvuav_sim.viz.viewer import watch_in_thread

        port = check_viz_address("127.0.0.1", 0)
        cmd += ["--viz", "--viz-port", str(port)]
        viewer = watch_in_thread(port, timeout_s=timeout)
    with open(work / f"{name}.out", "w") as out:
        r = run_tree(cmd, _env(domain), timeout, stdout=out, stderr=subprocess.STDOUT)
    m = json.loads((run_dir / "metrics.json").read_text()) if (run_dir / "metrics.json").is_file() else {}
    t_start, t_end, plant_steps = plant_log(run_dir / "logs" / "plant.log") \
        if (run_dir / "logs" / "plant.log").is_file() else (None, None, None)
    lockstep = t_end - t_start if t_start is not None and t_end is not None else None
    steps = plant_steps or m.get("steps", 0)
    procs = r["sampler"].summary(steps)
    block = {"scenario": scenario, "how": "python -m usvuav_sim.run.launcher (what scripts/run.sh execs), one process "
             "per node, recording on; lock-step part from the plant log's start and end lines",
             **_run_block(m, steps, lockstep, run_dir, procs, plant_steps), "run_sh_wall_s": round(r["wall_s"], 2),
             "returncode": r["returncode"], "other_load_cores": r["other_load_cores"]}
    if lockstep:
        w = block["lockstep_cpu"] = _window_block(r["sampler"], t_start, t_end, steps)
        block["other_load_cores"] = w.get("other_load_cores")
        nodes = {k: v for k, v in w.get("processes", {}).items() if k != "launcher"}
        block["busiest_process"] = max(nodes, key=lambda k: nodes[k]["cpu_s"]) if nodes else None
    if viewer is not None:
        thread, seen = viewer
        thread.join(30.0)
        got = sum(seen["counts"].values())
        block["viewer"] = {"how": "a Foxglove WebSocket client (usvuav_sim.viz.viewer) subscribed to every "
                           "advertised topic, reading from before step 0 to the end",
                           "topics_subscribed": seen["subscribed"], "messages_received": got,
                           "time_messages": seen["times"], "error": seen["error"],
                           "per_topic": seen["counts"]}
    return block


def _window_block(sampler, t_start: float, t_end: float, steps: int) -> dict:
    w = sampler.window(t_start, t_end)
    for p in w.get("processes", {}).values():
        p["cpu_ms_per_step"] = round(1000 * p["cpu_s"] / steps, 3) if steps else None
    w["note"] = ("CPU and largest sampled RSS of each process between the plant's start and end log lines "
                 "(0.25 s sampling): the run itself, without the metrics computed after it")
    return w


def measure_single_process(scenario: str, seed, domain: int, work: Path, timeout: float,
                           profile_to: Path | None) -> dict:
    run_dir = work / "single_process"
    # not --quiet: the plant's start and end log lines (on stderr here) time the lock-step part
    from usvuav_sim.run import single_process

    cmd = _py(single_process.__name__, profile_to) + ["--scenario", scenario, "--out", str(run_dir)]
    cmd += ["--seed", str(seed)] if seed is not None else []
    log = work / "single_process.out"
    with open(log, "w") as out:
        r = run_tree(cmd, _env(domain), timeout, stdout=out, stderr=subprocess.STDOUT)
    m = json.loads((run_dir / "metrics.json").read_text()) if (run_dir / "metrics.json").is_file() else {}
    sp = m.get("single_process", {})
    t_start, t_end, plant_steps = plant_log(log)
    steps = plant_steps or sp.get("steps") or m.get("steps", 0)
    procs = r["sampler"].summary(steps)
    lockstep = t_end - t_start if t_start is not None and t_end is not None else sp.get("lockstep_s")
    ru = r["rusage"]
    if ru is not None and "single_process" in procs:
        procs["single_process"]["peak_rss_mb"] = round(max(procs["single_process"]["peak_rss_mb"],
                                                           ru.ru_maxrss / 1024), 1)
        procs["single_process"]["cpu_s"] = round(max(procs["single_process"]["cpu_s"], ru.ru_utime + ru.ru_stime), 2)
    block = {"scenario": scenario, "how": "python -m usvuav_sim.run.single_process: every node in one process, one "
             "Context, one EventsExecutor, recording on; lock-step part from the plant's start and end log lines",
             **_run_block(m, steps, lockstep, run_dir, procs, steps), "returncode": r["returncode"],
             "other_load_cores": r["other_load_cores"], "lockstep_s_reported_by_run": sp.get("lockstep_s")}
    if t_start is not None and t_end is not None:
        block["lockstep_cpu"] = _window_block(r["sampler"], t_start, t_end, steps)
        block["other_load_cores"] = block["lockstep_cpu"].get("other_load_cores")
    if profile_to is not None:
        block["profiled"] = str(profile_to)
    return block


def measure_cores(scenario: str, seed, work: Path, timeout: float, profile_to: Path | None) -> dict:
    cmd = _py(_MODULE, profile_to) + ["--cores", scenario]
    cmd += ["--seed", str(seed)] if seed is not None else []
    res = _run_json(cmd, 0, work / "cores.json", timeout)
    block = {"scenario": scenario, "how": "guidance LVS (+LVA), both controllers, quantizers, ship and quadrotor "
             "models, waves and wind called in a plain Python loop (no rclpy, no messages)",
             **res["json"], "processes": res["processes"], "returncode": res["returncode"],
             "other_load_cores": res["other_load_cores"]}
    block["peak_rss_mb"] = next(iter(res["processes"].values()), {}).get("peak_rss_mb")
    if profile_to is not None:
        block["profiled"] = str(profile_to)
    return block


def _metrics_equal(work: Path) -> bool | None:
    a, b = work / "full_system" / "metrics.json", work / "single_process" / "metrics.json"
    if not (a.is_file() and b.is_file()):
        return None
    ma, mb = json.loads(a.read_text()), json.loads(b.read_text())
    keys = ("steps", "sim_time_s", "usv", "uav")
    return all(ma.get(k) == mb.get(k) for k in keys)


def cpu_ms_per_step_total(processes: dict) -> float | None:
    """The CPU ms a step of the processes of a lock-step window (``_window_block``), added up without
    the launcher's (its progress line is not a node); None for an empty window."""
    if not processes:
        return None
    return round(sum(p["cpu_ms_per_step"] or 0 for k, p in processes.items() if k != "launcher"), 3)


def capped_scenario_file(scenario: str, max_steps: int, work: Path) -> Path:
    """A copy of the scenario's file with ``plant.max_steps`` set: the full system of the floor
    graph's pairs, run for as many steps as the floor graph."""
    import yaml

    from usvuav_msgs_py.params import read_yaml_mapping, scenario_path

    data = read_yaml_mapping(scenario_path(scenario), "scenario")
    plant = data.setdefault("plant", {}).setdefault("ros__parameters", {})
    plant["max_steps"] = max_steps
    out = work / f"{Path(scenario).stem}_capped.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def paired_full_system(scenario: str, seed, domain: int, max_steps: int, work: Path):
    """The callable ``measure_floor_graph`` runs after each of its repeats: the full system (as
    ``measure_full_system``) for ``max_steps`` steps; its steps/s and CPU ms a step."""
    capped = capped_scenario_file(scenario, max_steps, work)

    def run(rep: int) -> dict:
        d = work / f"pair{rep}"
        d.mkdir(parents=True, exist_ok=True)
        b = measure_full_system(str(capped), seed, domain, d, 300)
        return {"steps": b.get("steps"), "steps_per_s": b.get("steps_per_s"), "returncode": b.get("returncode"),
                "cpu_ms_per_step": cpu_ms_per_step_total(b.get("lockstep_cpu", {}).get("processes", {}))}
    return run


def _graph_rate(r: dict | None):
    """steps/s of a floor-graph run (or variant) that delivered every every-step message, else None."""
    return (r or {}).get("steps_per_s") if (r or {}).get("all_done") else None


def _full_system_rate(f: dict | None):
    """steps/s of a paired full-system run that ended with code 0, else None."""
    return (f or {}).get("steps_per_s") if (f or {}).get("returncode") == 0 else None


def _ratio(a, b):
    return round(a / b, 3) if a and b else None


def pair_ratios(runs: list) -> list:
    """full system / floor graph steps/s of each pair (None where either is missing or incomplete)."""
    return [_ratio(_full_system_rate(r.get("paired_full_system")), _graph_rate(r)) for r in runs]


# which node of the full system computes each part of the cores (closed_loop.PARTS)
NODE_OF_PART = {"environment": "plant", "ship_model": "plant", "uav_model": "plant", "guidance": "guidance",
                "usv_controller": "usv_controller", "uav_controller": "uav_controller",
                "quantizers": "quantizer_channel"}


def cores_work_by_node(us_per_step: dict) -> dict:
    """The ``cores`` block's microseconds a step, per node of the full system that computes them (0.1 us);
    a part no node is known to compute is an error, not a microsecond lost."""
    unknown = set(us_per_step) - set(NODE_OF_PART)
    if unknown:
        raise ValueError(f"cores parts without a node: {sorted(unknown)}")
    out = dict.fromkeys((*dict.fromkeys(NODE_OF_PART.values()), "recorder"), 0.0)
    for part, v in us_per_step.items():
        out[NODE_OF_PART[part]] += float(v or 0.0)
    return {k: round(v, 1) for k, v in out.items()}


def variant_ratios(runs: list, key: str) -> list:
    """A variant of the floor graph / the floor graph of the same repeat, steps/s (None where either
    is missing or did not deliver every message): ``key`` "with_cores" (the cores' arithmetic) or
    "bare_nodes" (the arithmetic and the messages' I/O)."""
    return [_ratio(_graph_rate(r.get(key)), _graph_rate(r)) for r in runs]


def full_system_over_bare_nodes(runs: list) -> list:
    """The pair's full system / the bare nodes of the same repeat (the floor graph with the cores'
    arithmetic and the messages' I/O), steps/s, None where missing: what the rest of our code costs."""
    return [_ratio(_full_system_rate(r.get("paired_full_system")), _graph_rate(r.get("bare_nodes"))) for r in runs]


def measure_floor_graph(scenario: str, seed, domain: int, steps: int, warmup: int, repeats: int, work: Path,
                        pair=None, with_cores: dict | None = None) -> dict:
    """The real nodes' topic graph traced (``floor_graph.topic_graph``), then run ``repeats`` times by
    six forwarding processes for ``warmup + steps`` lock-step steps (the last ``steps`` timed).

    ``pair`` (``paired_full_system``): run after each repeat, right after it, so that each floor-graph
    run has a full-system run beside it in time. This VM's speed moves by a quarter within seconds and
    by half within minutes (the same full-system run gave 390 to 829 steps/s within an hour), so a
    ratio of two measurements minutes apart says little; ``pair_ratios`` and their median say more.

    ``with_cores`` (node -> CPU us a step, ``cores_work_by_node``): before each repeat, the graph runs
    once with each node spending that much (``floor_graph.burn_cpu``), so the repeat and its pair stay
    adjacent: ``with_cores_ratios`` say what the cores' arithmetic alone costs the floor graph, the
    ceiling of ``full_system_over_floor_graph``. With it, the graph also runs as the bare nodes
    (``floor_graph --io``: that arithmetic and every message decoded, encoded, recorded as our nodes
    do): ``bare_nodes_ratios``, and ``full_system_over_bare_nodes`` with a pair. The two variants
    alternate in order from repeat to repeat."""
    from usvuav_sim.run import floor_graph as FG

    cmd = _py(_FLOOR_GRAPH) + ["--trace", scenario] + (["--seed", str(seed)] if seed is not None else [])
    graph_file = work / "graph.json"
    tr = _run_json(cmd, domain, graph_file, 120)
    graph = tr["json"]
    block = {"how": "the topic graph of the real nodes traced in a short run (run/floor_graph.py), then one "
             "process per node with the same publishers, raw subscriptions and QoS, publishing real messages' "
             "bytes in lock-step (deliveries counted per topic), no models, no control, no bag",
             "scenario": scenario, "trace_returncode": tr["returncode"]}
    if not graph:
        return block
    total = steps + warmup + 1  # (the plant times steps warmup .. total - 1)

    def run_graph(tag: str, us: dict, io: bool = False) -> tuple:
        """One run of the graph, node -> ``us`` CPU microseconds a step, ``io`` (``floor_graph --io``):
        (run, window, processes, other load)."""
        outs, ps = {}, []
        for name in graph["nodes"]:
            outs[name] = work / f"graph{tag}_{name}.json"
            with open(outs[name], "w") as f:
                ps.append(subprocess.Popen(_py(_FLOOR_GRAPH) + ["--node", name, "--graph", str(graph_file), "--steps",
                                                             str(total), "--warmup", str(warmup),
                                                             "--work-us", str(us.get(name, 0.0))]
                                           + (["--io", "--bag-dir", str(work / f"bag{tag}")] if io else []),
                                           env=_env(domain), stdout=f, start_new_session=True))
        s = ProcSampler([p.pid for p in ps])
        s.sample()
        s.start()
        for p in ps:
            try:
                p.wait(timeout=150)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
        s.stop()
        res = []
        for name, f in outs.items():
            lines = f.read_text().strip().splitlines()
            res.append(json.loads(lines[-1]) if lines else {"node": name, "done": False, "published": {},
                                                             "delivered": {}})
        owner = next(r for r in res if r["node"] == graph["clock_owner"])
        run = {"steps_per_s": owner.get("steps_per_s"), "all_done": all(r["done"] for r in res),
               **FG.delivered_per_step([r for r in res if r["published"] or r["delivered"]], graph, total)}
        window = _window_block(s, owner["t0"], owner["t1"], steps) if owner.get("t1") else {}
        if window.get("processes"):
            run["cpu_ms_per_step"] = cpu_ms_per_step_total(window["processes"])
        return run, window, s.summary(total), s.window(s.timeline[0][0], s.timeline[-1][0]).get("other_load_cores")

    def variant(tag: str, io: bool) -> dict:
        r, win = run_graph(tag, with_cores, io)[:2]
        return {**{k: r.get(k) for k in ("steps_per_s", "all_done", "cpu_ms_per_step")},
                # per process: all threads and the Python thread alone, ms a step
                "processes": {n: {"cpu_ms_per_step": p["cpu_ms_per_step"],
                                  "main_ms_per_step": round(1000 * p["main_thread_cpu_s"] / steps, 3)
                                  if p.get("main_thread_cpu_s") is not None else None}
                              for n, p in (win.get("processes") or {}).items()}}

    bare_error = None
    if with_cores:  # the bare nodes replay what --io can encode and decode: checked once, here
        try:
            for g in graph["nodes"].values():
                FG.io_encoders(g)
        except ValueError as e:
            bare_error = str(e)
    runs, procs, other, windows = [], [], [], []
    for rep in range(repeats):
        # first the variants (the graph with the cores' arithmetic in its nodes, and the bare nodes:
        # that and the messages' I/O; their order alternates), then the floor graph and its pair
        order = ("with_cores", "bare_nodes") if rep % 2 == 0 else ("bare_nodes", "with_cores")
        variants = {key: variant(f"{rep}_{key}", key == "bare_nodes") for key in (order if with_cores else ())
                    if not (key == "bare_nodes" and bare_error)}
        run, window, summary, load = run_graph(str(rep), {})
        runs.append(run)
        windows.append(window)
        procs.append(summary)
        other.append(load)
        run.update(variants)
        if pair is not None:
            run["paired_full_system"] = pair(rep)
    rates = [r["steps_per_s"] for r in runs if r["steps_per_s"]]
    med = sorted(range(len(runs)), key=lambda i: runs[i]["steps_per_s"] or 0)[len(runs) // 2]
    block.update({
        "graph": {"totals": graph["totals"], "rules": {n: f"{g['rule']} (lead {g['lead']})"
                                                       for n, g in graph["nodes"].items()},
                  "topics": graph["topics"]},
        "steps_per_s": statistics.median(rates) if rates else None,
        "steps_per_s_min": min(rates) if rates else None, "steps_per_s_max": max(rates) if rates else None,
        "repeats": repeats, "steps": steps, "warmup_steps": warmup, "runs": runs,
        "all_done": all(r["all_done"] for r in runs),
        "lockstep_cpu": windows[med], "processes": procs[med],
        "other_load_cores": max((o for o in other if o is not None), default=None),
        "other_load_cores_timed": windows[med].get("other_load_cores")})
    if pair is not None:
        block["pair_ratios"] = pair_ratios(runs)
    if with_cores:
        block["with_cores_us_per_step"] = with_cores
        block["with_cores_ratios"] = variant_ratios(runs, "with_cores")
        block["bare_nodes_ratios"] = variant_ratios(runs, "bare_nodes")
        if bare_error:
            block["bare_nodes_error"] = bare_error
        if pair is not None:
            block["full_system_over_bare_nodes"] = full_system_over_bare_nodes(runs)
    return block


def median_index(values: list) -> int | None:
    """Index of the median of the values that are not None (the lower one of an even count), None if
    there is none."""
    known = sorted((v, i) for i, v in enumerate(values) if v is not None)
    return known[(len(known) - 1) // 2][1] if known else None


def median_interval(values: list, level: float = 0.95) -> tuple | None:
    """Distribution-free interval of the median of the values that are not None: (low, high,
    coverage), the order statistics x_(k) and x_(n+1-k) with the largest k whose coverage
    P(k <= B <= n - k), B ~ Binomial(n, 1/2), is at least ``level`` (the smallest and the largest
    value, with the coverage they give, when no k reaches it); None for no value."""
    from scipy.stats import binom

    xs = sorted(v for v in values if v is not None)
    n = len(xs)
    if n == 0:
        return None
    best = (xs[0], xs[-1], float(binom.cdf(n - 1, n, 0.5) - binom.cdf(0, n, 0.5)) if n > 1 else 0.0)
    for k in range(1, n // 2 + 1):
        cover = float(binom.cdf(n - k, n, 0.5) - binom.cdf(k - 1, n, 0.5))
        if cover < level:
            break
        best = (xs[k - 1], xs[n - k], cover)
    return best


def measure_campaign(scenario: str, runs: int, max_steps: int | None, overhead_tasks: int, domain_base: int,
                     work: Path, repeats: int = 5) -> dict:
    """The same small campaign on a LocalCluster of 1 and of 2 workers (``bench_campaign``), each in
    a process of its own, sampled; runs per minute, their ratio, the per-task overhead, and the
    10,000-run estimate from them (``bench_campaign.estimate``).

    The pair (1 worker, then 2) is measured ``repeats`` times in turn: this VM's speed changes from
    one minute to the next (one worker ran 51 to 100 runs a minute within an hour, and single
    pairs' ratios went from 0.75 to 3.02 on one day), so one pair says little. ``two_over_one`` is
    the median of the pairs' ratios (``two_over_one_pairs`` each), ``by_workers`` the pair that
    gave it."""
    from usvuav_sim.run import bench_campaign as BC

    block = {"how": f"{runs} single-process runs of {scenario} (seeds 1..{runs}) as one campaign on a LocalCluster "
             "of N single-threaded workers (run/dask_engine.py, as campaign.sh); runs per minute from their "
             "submission to the last result written; per-task overhead from no-op tasks on the same cluster; "
             f"1 then 2 workers, {repeats} times in turn, the median pair's ratio",
             "scenario": scenario, "runs": runs, "max_steps": max_steps, "repeats": repeats, "by_workers": {}}
    pairs = []
    for rep in range(repeats):
        pair = {}
        for n in (1, 2):
            out = work / f"campaign_{rep}_{n}"
            cmd = _py(_BENCH_CAMPAIGN) + ["--workers", str(n), "--runs", str(runs), "--out", str(out), "--scenario",
                                          scenario, "--overhead-tasks", str(overhead_tasks), "--domain-base",
                                          str(domain_base)]
            cmd += ["--max-steps", str(max_steps)] if max_steps else []
            with open(work / f"campaign_{rep}_{n}.json", "w") as f:
                r = run_tree(cmd, _env(domain_base), 600, stdout=f)
            lines = (work / f"campaign_{rep}_{n}.json").read_text().strip().splitlines()
            part = json.loads(lines[-1]) if lines and r["returncode"] == 0 else {"returncode": r["returncode"]}
            if "t1" in part:
                w = r["sampler"].window(part["t0"], part["t1"])
                part.update(cores_busy=w.get("cores_busy"), other_load_cores=w.get("other_load_cores"))
                part["idle_cores"] = r["sampler"].window(part["idle_t0"], part["idle_t1"]).get("cores_busy")
            pair[str(n)] = part
        one, two = (pair[k].get("runs_per_min") for k in ("1", "2"))
        pairs.append((round(two / one, 3) if one and two else None, pair))
    block["two_over_one_pairs"] = [p[0] for p in pairs]
    i = median_index(block["two_over_one_pairs"])
    if i is not None:
        ratio, pair = pairs[i]
        block["by_workers"] = pair
        one, two = pair["1"]["runs_per_min"], pair["2"]["runs_per_min"]
        over = pair["2"]["overhead"]
        block.update(runs_per_min_1_worker=one, runs_per_min_2_workers=two, two_over_one=ratio,
                     task_overhead_ms=over["ms_per_task"], task_round_trip_ms=over["round_trip_ms"],
                     # one run per core of a busy host: the 2-worker rate per worker
                     estimate_10000_runs=BC.estimate(two / 2, over["ms_per_task"]))
    else:
        block["by_workers"] = pairs[-1][1] if pairs else {}
    block["other_load_cores"] = max((p.get("other_load_cores") or 0 for _, pair in pairs for p in pair.values()),
                                    default=None)
    return block


def machine_info() -> dict:
    cpu = ""
    for line in _read("/proc/cpuinfo").splitlines():
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    mem = re.search(r"MemTotal:\s+(\d+)", _read("/proc/meminfo"))
    return {"cores": os.cpu_count(), "cpu_model": cpu, "mem_total_mb": int(mem.group(1)) // 1024 if mem else None,
            "kernel": platform.release(), "platform": platform.platform(), "loadavg_at_start": os.getloadavg()}


def versions() -> dict:
    from importlib import metadata

    def v(*dists):
        for d in dists:
            try:
                return metadata.version(d)
            except metadata.PackageNotFoundError:
                continue
        return None

    return {"python": platform.python_version(), "rclpy": v("ros-rclpy", "ros-jazzy-rclpy", "rclpy"),
            "numpy": v("numpy"), "rosbags": v("rosbags"), "mcap": v("mcap"), "fastdds": v("ros-fastrtps"),
            "rmw": os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp") + " " + (v("ros-rmw-fastrtps-cpp") or "")}


# ============================================================ output

def _f(x, fmt="{:.0f}"):
    return "-" if x is None else fmt.format(x)


def print_table(r: dict) -> None:
    rows = [("measurement", "scenario", "steps", "steps/s", "x real time", "lock-step s", "wall s",
             "peak RSS MB max/sum (whole | lock-step)", "bag MB/sim min", "other load")]
    fl = r.get("floor")
    if fl:
        rows.append(("floor (3-process ring)", "-", _f(fl["steps"]), _f(fl["steps_per_s"]) +
                     f" ({_f(fl['steps_per_s_min'])}-{_f(fl['steps_per_s_max'])})", "-", "-", "-",
                     _rss(fl["processes"]), "-", _f(fl["other_load_cores"], "{:.2f}")))
        op = fl["one_process"]
        rows.append(("floor, ring in 1 process", "-", _f(fl["steps"]), _f(op["steps_per_s"]), "-", "-", "-",
                     _f(op["peak_rss_mb"]), "-", _f(op.get("other_load_cores"), "{:.2f}")))
    fg = r.get("floor_graph")
    if fg and fg.get("steps_per_s"):
        rows.append((f"floor graph ({len(fg['graph']['rules'])} processes)", fg["scenario"], _f(fg["steps"]),
                     _f(fg["steps_per_s"]) + f" ({_f(fg['steps_per_s_min'])}-{_f(fg['steps_per_s_max'])})", "-",
                     "-", "-", _rss(fg["processes"]), "-", _f(fg.get("other_load_cores_timed"), "{:.2f}")))
    for key, name in (("full_system", "full system, 1 process/node"), ("viz", "full system + --viz + viewer"),
                      ("single_process", "single process")):
        b = r.get(key)
        if b:
            rows.append((name, b["scenario"], _f(b["steps"]), _f(b["steps_per_s"]), _f(b["sim_time_factor"], "{:.1f}"),
                         _f(b["lockstep_s"], "{:.1f}"), _f(b["wall_time_s"], "{:.1f}"),
                         _rss(b["processes"]) + " | " + _rss(b.get("lockstep_cpu", {}).get("processes", {})),
                         _f(b["bag_mb_per_sim_min"], "{:.2f}"), _f(b.get("other_load_cores"), "{:.2f}")))
    c = r.get("cores")
    if c:
        rows.append(("cores, plain Python", c["scenario"], _f(c.get("steps")), _f(c.get("steps_per_s")),
                     _f(c.get("sim_time_factor"), "{:.1f}"), _f(c.get("lockstep_s"), "{:.1f}"), "-",
                     _f(c.get("peak_rss_mb")), "-", _f(c.get("other_load_cores"), "{:.2f}")))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    print("(other load: cores kept busy by processes outside the measurement meanwhile)")
    for j, row in enumerate(rows):
        print("  ".join(cell.ljust(w) if i < 2 else cell.rjust(w) for i, (cell, w) in enumerate(zip(row, widths))))
        if j == 0:
            print("  ".join("-" * w for w in widths))
    fs = r.get("full_system")
    if fs and fs.get("lockstep_cpu", {}).get("processes"):
        w = fs["lockstep_cpu"]
        print(f"\nfull system, CPU per process during the lock-step part ({w['cores_busy']:.2f} cores busy; "
              "main = the Python thread, the rest is Fast DDS threads):")
        for name, p in sorted(w["processes"].items(), key=lambda kv: -kv[1]["cpu_s"]):
            whole = fs["processes"].get(name, {})
            print(f"  {name:18s} {p['cpu_ms_per_step']:6.3f} ms/step ({p['cpu_s']:5.1f} s, main thread "
                  f"{p['main_thread_cpu_s']:5.1f} s), RSS {p['peak_rss_mb']:6.1f} MB in the lock-step, "
                  f"peak {whole.get('peak_rss_mb', 0):6.1f} MB")
    if fg and fg.get("graph"):
        t = fg["graph"]["totals"]
        m = fg["runs"][0] if fg.get("runs") else {}
        print(f"\nfloor graph: per step {t['publications_per_step']} publications and {t['deliveries_per_step']} "
              f"deliveries (every-step topics, traced from the real nodes; measured "
              f"{_f(m.get('publications_per_step'), '{:g}')} and {_f(m.get('deliveries_per_step'), '{:g}')}), "
              f"{t['bytes_per_step']} bytes; /diagnostics {t['periodic_publications_per_step']} per step; every "
              f"message delivered: {fg.get('all_done')}")
        if fs and fs.get("lockstep_cpu", {}).get("processes") and fg.get("lockstep_cpu", {}).get("processes"):
            print("  CPU ms per step, full system | floor graph (the difference: our code in that process):")
            full, floor = fs["lockstep_cpu"]["processes"], fg["lockstep_cpu"]["processes"]
            for name in fg["graph"]["rules"]:
                a, b = full.get(name, {}).get("cpu_ms_per_step"), floor.get("graph_" + name, {}).get("cpu_ms_per_step")
                if a is not None and b is not None:
                    print(f"  {name:18s} {a:6.3f} | {b:6.3f}  ({a - b:+.3f})")
            a, b = fs["lockstep_cpu"]["cores_busy"], fg["lockstep_cpu"]["cores_busy"]
            print(f"  cores busy         {a:6.2f} | {b:6.2f}")
    if fg and fg.get("pair_ratios"):
        print(f"\nfloor graph and full system in pairs ({fg['steps']} + {fg['warmup_steps']} steps each, the full system "
              "right after the floor graph; before them the floor graph with the cores' arithmetic and as the bare "
              "nodes: the arithmetic and the messages' I/O), steps/s and CPU ms a step:")
        n = len(fg["runs"])
        tops = zip(fg.get("with_cores_ratios") or [None] * n, fg.get("bare_nodes_ratios") or [None] * n)
        for run, ratio, (top, top_io) in zip(fg["runs"], fg["pair_ratios"], tops):
            f, w, wi = run.get("paired_full_system") or {}, run.get("with_cores") or {}, run.get("bare_nodes") or {}
            print(f"  floor graph {_f(run.get('steps_per_s')):>5} ({_f(run.get('cpu_ms_per_step'), '{:.2f}')} ms), "
                  + (f"with the cores {_f(w.get('steps_per_s')):>5} ({_f(w.get('cpu_ms_per_step'), '{:.2f}')} ms): "
                     f"{_f(top, '{:.2f}')}, " if w else "")
                  + (f"bare nodes {_f(wi.get('steps_per_s')):>5} ({_f(wi.get('cpu_ms_per_step'), '{:.2f}')} ms): "
                     f"{_f(top_io, '{:.2f}')}, " if wi else "")
                  + f"full system {_f(f.get('steps_per_s')):>5} ({_f(f.get('cpu_ms_per_step'), '{:.2f}')} ms): "
                  f"{_f(ratio, '{:.2f}')}")
    cp = r.get("campaign")
    if cp and cp.get("two_over_one"):
        one, two = cp["by_workers"]["1"], cp["by_workers"]["2"]
        print(f"\ncampaign ({cp['runs']} runs of {cp['scenario']}, {_f(one.get('steps_per_run'))} steps each): "
              f"{cp['runs_per_min_1_worker']:.1f} runs/min with 1 worker, {cp['runs_per_min_2_workers']:.1f} with 2 "
              f"(x {cp['two_over_one']:.2f}, the median of the pairs' "
              f"{', '.join(f'{x:.2f}' for x in cp['two_over_one_pairs'] if x is not None)}; "
              "issue 15 asks >= 1.7); other load "
              f"{_f(one.get('other_load_cores'), '{:.2f}')} and {_f(two.get('other_load_cores'), '{:.2f}')}; "
              f"cluster start {one['cluster_start_s']:.2f} / {two['cluster_start_s']:.2f} s; the idle cluster and "
              f"client keep {_f(one.get('idle_cores'), '{:.2f}')} / {_f(two.get('idle_cores'), '{:.2f}')} cores busy")
        print(f"  scheduler per task: {cp['task_overhead_ms']:.2f} ms ({two['overhead']['tasks']} no-op tasks in "
              "flight), "
              f"{cp['task_round_trip_ms']:.2f} ms one at a time")
        e = cp["estimate_10000_runs"]
        print(f"  estimate: {e['runs']} runs on {e['hosts']} x {e['cores_per_host']} workers: {e['waves']} waves x "
              f"{e['run_s']:.2f} s = {e['compute_s'] / 60:.1f} min (scheduler busy {e['scheduler_busy_s']:.0f} s, "
              f"{100 * e['scheduler_load']:.1f} % of it)")
    sp = r.get("single_process")
    if sp and sp.get("lockstep_cpu", {}).get("processes"):
        p = next(iter(sp["lockstep_cpu"]["processes"].values()))
        print(f"\nsingle process, lock-step part: {p['cpu_ms_per_step']:.3f} ms CPU/step, main thread "
              f"{p['main_thread_cpu_s']:.1f} of {p['cpu_s']:.1f} s, {sp['lockstep_cpu']['cores_busy']:.2f} cores busy")
    if c and c.get("us_per_step"):
        print("\ncores, us per step: " + ", ".join(f"{k} {v:.0f}" for k, v in c["us_per_step"].items()))
    for key in ("full_system", "single_process"):
        b = r.get(key)
        if b and not b.get("bag_complete", True):
            print(f"\n{key}: the bag holds {b['bag_steps']} of the {b['steps']} steps the plant ran "
                  "(the recorder lost the end of the run)")
    v = r.get("viz", {}).get("viewer")
    if v:
        print(f"\nviz: the viewer got {v['messages_received']} messages on {v['topics_subscribed']} topics "
              f"and {v['time_messages']} time updates" + (f"; error: {v['error']}" if v["error"] else ""))
    if "metrics_identical" in r:
        print(f"\nsingle-process metrics identical to the full system's: {r['metrics_identical']}")
    if r.get("ratios"):
        paired = any(x is not None for x in (fg or {}).get("pair_ratios", []))
        how = {"full_system_over_floor_graph": "; the median of the pairs" if paired else "; the two blocks",
               "full_system_over_floor_graph_blocks": "the two blocks"}
        print("\nratios (asked): " + ", ".join(
            f"{k} {v:.2f} ({RATIO_TARGETS.get(k, '')}{how.get(k, '')})".replace("()", "(-)")
            for k, v in r["ratios"].items()))
        iv = r.get("ratio_intervals") or {}
        if iv:
            print("  distribution-free intervals of those medians (over the repeats): " + "; ".join(
                f"{k} {lo:.2f} to {hi:.2f} ({100 * c:.1f} %)" for k, (lo, hi, c) in iv.items()))


# what the issues ask of each ratio (printed beside it; nothing is asserted)
RATIO_TARGETS = {"full_system_over_floor": ">= 0.6, issue 7",
                 "full_system_over_floor_graph": ">= 0.8, issue 15",
                 "floor_graph_with_cores_over_floor_graph": "the ceiling of full_system_over_floor_graph",
                 "bare_nodes_over_floor_graph": "nodes that only compute, decode, encode and record",
                 "full_system_over_bare_nodes": "the price of the rest of our code",
                 "single_process_over_full_system": ">= 3, issue 7", "cores_over_full_system": ">= 5, issue 7",
                 "viz_over_full_system": ">= 0.9, issue 16"}


# the repeat-by-repeat lists of the floor graph's block behind the ratios of the same names
_REPEAT_RATIOS = {"full_system_over_floor_graph": "pair_ratios",
                  "floor_graph_with_cores_over_floor_graph": "with_cores_ratios",
                  "bare_nodes_over_floor_graph": "bare_nodes_ratios",
                  "full_system_over_bare_nodes": "full_system_over_bare_nodes"}


def ratios(r: dict) -> dict:
    """The ratios issues 7 and 15 name, from the blocks measured in this run (numbers only).
    ``full_system_over_floor_graph`` is the median of the floor graph's pairs when it has them
    (``pair_ratios``), the ratio of the two blocks (kept as ``..._blocks``) otherwise;
    ``floor_graph_with_cores_over_floor_graph``, ``bare_nodes_over_floor_graph`` and
    ``full_system_over_bare_nodes`` the medians of the floor graph's ``with_cores_ratios``,
    ``bare_nodes_ratios`` and ``full_system_over_bare_nodes``."""
    sps = {k: r[k]["steps_per_s"] for k in ("floor", "floor_graph", "full_system", "single_process", "cores")
           if isinstance(r.get(k), dict) and r[k].get("steps_per_s")}
    fgb = r.get("floor_graph") or {}
    paired = [x for x in fgb.get("pair_ratios", []) if x is not None]
    out = {}
    # the pairs' ratio and its ceilings (the cores' arithmetic in the floor graph, and that with the
    # messages' decoding, encoding and recording: the bare nodes), each the lower middle one of an
    # even count (a repeat that was measured, as median_index picks)
    for name, key in _REPEAT_RATIOS.items():
        xs = [x for x in fgb.get(key, []) if x is not None]
        if xs:
            out[name] = statistics.median_low(xs)
    if "full_system" not in sps:
        return out
    full = sps["full_system"]
    if "floor" in sps:
        out["full_system_over_floor"] = full / sps["floor"]
    if "floor_graph" in sps:
        out["full_system_over_floor_graph_blocks" if paired else "full_system_over_floor_graph"] = \
            full / sps["floor_graph"]
    if "single_process" in sps:
        out["single_process_over_full_system"] = sps["single_process"] / full
    if "cores" in sps:
        out["cores_over_full_system"] = sps["cores"] / full
    if isinstance(r.get("viz"), dict) and r["viz"].get("steps_per_s"):
        out["viz_over_full_system"] = r["viz"]["steps_per_s"] / full  # issue 16 asks >= 0.9
    return out


def ratio_intervals(r: dict) -> dict:
    """Per ratio taken as a median over the floor graph's repeats: [low, high, coverage] of its
    distribution-free 95 % interval (``median_interval``; with 5 repeats the smallest and the
    largest, 93.75 %: ``--graph-repeats`` 10 or more for 95 %)."""
    fg = r.get("floor_graph") or {}
    out = {}
    for name, key in _REPEAT_RATIOS.items():
        iv = median_interval(fg.get(key) or [])
        if iv is not None:
            out[name] = [round(iv[0], 3), round(iv[1], 3), round(iv[2], 4)]
    return out


def _rss(procs: dict) -> str:
    if not procs:
        return "-"
    v = [p["peak_rss_mb"] for p in procs.values()]
    return f"{max(v):.0f} / {sum(v):.0f}" if len(v) > 1 else f"{v[0]:.0f}"


# ============================================================ command line

def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="bench.sh", description="Benchmark the closed loop against the ROS floor "
                                 "(numbers only, no pass/fail).")
    ap.add_argument("--out", type=Path, default=Path("bench.json"), help="where to write the results (bench.json)")
    ap.add_argument("--quick", action="store_true", help="short scenario (ship_short), a short floor and floor "
                    "graph, a 4-run campaign: ~70 s")
    ap.add_argument("--scenario", help="scenario of full_system, single_process and cores (default mission, "
                    "with --quick ship_short)")
    ap.add_argument("--seed", type=int, help="seed of the runs (default: the scenario's)")
    ap.add_argument("--only", default=",".join(BLOCKS), help="comma-separated subset of " + ", ".join(BLOCKS))
    ap.add_argument("--floor-steps", type=int, help="ring round trips timed (default 3000, --quick 1000)")
    ap.add_argument("--floor-repeats", type=int, help="ring runs (default 3, --quick 1)")
    ap.add_argument("--graph-repeats", type=int, help="floor-graph runs, each followed by a full-system run of as "
                    "many steps when full_system is measured too (default 5, --quick 1)")
    ap.add_argument("--campaign-runs", type=int, help="runs of the campaign block (default 20, --quick 4)")
    ap.add_argument("--campaign-repeats", type=int,
                    help="times the campaign block's pair (1, then 2 workers) is measured (default 5, --quick 1)")
    ap.add_argument("--keep", type=Path, help="keep the runs (bags, logs) in this folder")
    ap.add_argument("--profile", type=Path, help="run single_process and cores under cProfile, .prof files here "
                    "(their numbers are then not comparable)")
    # internal: the pieces that run in processes of their own
    ap.add_argument("--ring-node", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--ring-inprocess", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--ring-size", type=int, default=RING_SIZE, help=argparse.SUPPRESS)
    ap.add_argument("--steps", type=int, default=3000, help=argparse.SUPPRESS)
    ap.add_argument("--warmup", type=int, default=200, help=argparse.SUPPRESS)
    ap.add_argument("--cores", metavar="SCENARIO", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)

    if args.ring_node is not None:
        sys.exit(ring_node(args.ring_node, args.ring_size, args.steps + args.warmup, args.warmup, 90.0))
    if args.ring_inprocess:
        sys.exit(ring_inprocess(args.ring_size, args.steps + args.warmup, args.warmup, 90.0))
    if args.cores:
        from usvuav_sim.run.system import load_system_config

        cfg = load_system_config(args.cores, {"/**": {"seed": args.seed}} if args.seed is not None else None)
        print(json.dumps(run_cores(cfg)), flush=True)
        sys.exit(0)

    only = {s.strip() for s in args.only.split(",") if s.strip()}
    unknown = only - set(BLOCKS)
    if unknown:
        ap.error(f"--only: unknown {sorted(unknown)}")
    scenario = args.scenario or ("ship_short" if args.quick else "mission")
    floor_steps = args.floor_steps or (1000 if args.quick else 3000)
    floor_repeats = args.floor_repeats or (1 if args.quick else 3)
    graph_repeats = args.graph_repeats or (1 if args.quick else 5)
    from usvuav_sim.run.system import default_domain_id

    base = default_domain_id(7)
    domains = {k: (base + i) % 233 for i, k in enumerate(("floor", "floor_ip", "full_system", "single_process",
                                                          "floor_graph", "campaign", "viz"))}
    campaign_runs = args.campaign_runs or (4 if args.quick else 20)
    campaign_repeats = args.campaign_repeats or (1 if args.quick else 5)
    if args.profile:
        args.profile.mkdir(parents=True, exist_ok=True)
    t_bench = time.monotonic()
    results = {"machine": machine_info(), "versions": versions(),
               "settings": {"scenario": scenario, "seed": args.seed, "quick": args.quick,
                            "floor_steps": floor_steps, "floor_repeats": floor_repeats, "graph_repeats": graph_repeats,
                            "campaign_runs": campaign_runs,
                            "campaign_repeats": campaign_repeats,
                            "ros_domain_ids": domains, "profiled": bool(args.profile),
                            "discovery_range": os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")}}
    tmp = None
    if args.keep:
        work = args.keep
        work.mkdir(parents=True, exist_ok=True)
        for d in ("full_system", "viz", "single_process", *(f"pair{i}" for i in range(graph_repeats))):
            if (work / d).exists():
                ap.error(f"--keep: {work / d} exists")
    else:
        tmp = tempfile.TemporaryDirectory(prefix="usvuav-bench-")
        work = Path(tmp.name)
    try:
        if "floor" in only:
            print(f"bench: floor ({floor_repeats} x {floor_steps} ring round trips)", file=sys.stderr, flush=True)
            results["floor"] = measure_floor(domains["floor"], floor_steps, 200, floor_repeats, work)
        if "floor_graph" in only:
            then = ", each followed by the full system for as many" if "full_system" in only else ""
            print(f"bench: floor graph of {scenario} ({graph_repeats} x {floor_steps} steps{then}; before each, the "
                  "graph with the cores' arithmetic and as the bare nodes)", file=sys.stderr, flush=True)
            # with the full system asked too, each floor-graph run is followed by a full-system run of as
            # many steps (the pairs whose median is full_system_over_floor_graph)
            pair = paired_full_system(scenario, args.seed, domains["full_system"], floor_steps + 200, work) \
                if "full_system" in only else None
            # and, before that, by the floor graph with the cores' arithmetic in its nodes (their us a step
            # measured now), and with it and the messages' I/O
            cores_us = measure_cores(scenario, args.seed, work, 300, None).get("us_per_step")
            results["floor_graph"] = measure_floor_graph(scenario, args.seed, domains["floor_graph"], floor_steps, 200,
                                                         graph_repeats, work, pair,
                                                         with_cores=cores_work_by_node(cores_us) if cores_us else None)
        if "full_system" in only:
            print(f"bench: full system, scenario {scenario}", file=sys.stderr, flush=True)
            results["full_system"] = measure_full_system(scenario, args.seed, domains["full_system"], work, 900)
        if "viz" in only:
            print(f"bench: full system with --viz and a viewer reading, scenario {scenario}", file=sys.stderr,
                  flush=True)
            results["viz"] = measure_full_system(scenario, args.seed, domains["viz"], work, 900, viz=True)
        if "single_process" in only:
            print(f"bench: single process, scenario {scenario}", file=sys.stderr, flush=True)
            results["single_process"] = measure_single_process(
                scenario, args.seed, domains["single_process"], work, 900,
                args.profile / "single_process.prof" if args.profile else None)
        if "cores" in only:
            print(f"bench: cores, scenario {scenario}", file=sys.stderr, flush=True)
            results["cores"] = measure_cores(scenario, args.seed, work, 900,
                                             args.profile / "cores.prof" if args.profile else None)
        if "campaign" in only:
            print(f"bench: campaign of {campaign_runs} ship_short runs on 1, then 2 workers, {campaign_repeats} times",
                  file=sys.stderr, flush=True)
            results["campaign"] = measure_campaign("ship_short", campaign_runs, 100 if args.quick else None,
                                                   200 if args.quick else 1000, domains["campaign"], work,
                                                   campaign_repeats)
        eq = _metrics_equal(work)
        if eq is not None:
            results["metrics_identical"] = eq
        results["ratios"] = ratios(results)
        results["ratio_intervals"] = ratio_intervals(results)
    finally:
        results["bench_wall_s"] = round(time.monotonic() - t_bench, 1)
        if tmp is not None:
            tmp.cleanup()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2, default=str) + "\n")
    print()
    print_table(results)
    print(f"\nbench: {results['bench_wall_s']} s; results in {args.out}")


if __name__ == "__main__":
    main()
