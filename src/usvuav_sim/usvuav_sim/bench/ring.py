"""Block ``floor``: a bare ring of DDS nodes, one message a hop, as many hops as the loop's critical
path per step (see :mod:`usvuav_sim.bench`).

``python -m usvuav_sim.bench.ring --node I`` is node I of the ring in a process of its own (node 0
starts the ring, times it and prints one JSON line); ``--inprocess``: the whole ring in one process.
:func:`measure_floor` starts them, sampled, in the bench's process.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

from usvuav_sim.bench.common import env, py, run_json
from usvuav_sim.bench.proc import RING, sampled_wait

RING_SIZE = 3  # hops per step on the loop's critical path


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
    return {
        "steps": n,
        "time_s": st["t1"] - st["t0"] if ok else None,
        "steps_per_s": n / (st["t1"] - st["t0"]) if ok else None,
    }


def ring_node(index: int, size: int, steps: int, warmup: int, timeout: float) -> int:
    """One node of the ring (own process): forward each Clock to the next node; node 0
    starts the ring, times round trips warmup..steps and prints a JSON line."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    from rosgraph_msgs.msg import Clock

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
                names <= set(node.get_node_names())
                and pub.get_subscription_count() >= 1
                and sub.get_publisher_count() >= 1
            ):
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
    from rclpy.signals import SignalHandlerOptions
    from rosgraph_msgs.msg import Clock

    from usvuav_msgs_py import qos
    from usvuav_msgs_py.runtime import make_executor

    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    nodes = [rclpy.create_node(f"bench_ring{i}") for i in range(size)]
    pubs = [n.create_publisher(Clock, f"bench_ring/hop{i}", qos.LOOP) for i, n in enumerate(nodes)]
    st = {"done": False, "t0": None, "t1": None}

    first = _ring_starter(st, steps, warmup, pubs[0].publish)

    def forward(i):
        return lambda msg: pubs[i].publish(msg)

    subs = [
        n.create_subscription(Clock, f"bench_ring/hop{(i - 1) % size}", first if i == 0 else forward(i), qos.LOOP)
        for i, n in enumerate(nodes)
    ]
    ex = make_executor()
    for n in nodes:
        ex.add_node(n)
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline and not (
            all(p.get_subscription_count() >= 1 for p in pubs) and all(s.get_publisher_count() >= 1 for s in subs)
        ):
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


def measure_floor(domain: int, steps: int, warmup: int, repeats: int, work: Path) -> dict:
    """The ring ``repeats`` times in processes of its own on ROS domain ``domain`` (median steps/s,
    min and max beside), then once in one process on the next domain (``one_process``)."""
    runs, procs, other = [], {}, []
    for rep in range(repeats):
        ps = []
        out_f = work / f"ring{rep}.json"
        with open(out_f, "w") as out:
            for i in range(RING_SIZE):
                cmd = py(RING) + [
                    "--node",
                    str(i),
                    "--size",
                    str(RING_SIZE),
                    "--steps",
                    str(steps),
                    "--warmup",
                    str(warmup),
                ]
                ps.append(
                    subprocess.Popen(
                        cmd, env=env(domain), stdout=out if i == 0 else subprocess.DEVNULL, start_new_session=True
                    )
                )
            s = sampled_wait(ps, 90)
        line = out_f.read_text().strip().splitlines()
        r = json.loads(line[-1]) if line else {"steps_per_s": None}
        runs.append(r)
        other.append(s.window(s.timeline[0][0], s.timeline[-1][0]).get("other_load_cores"))
        if rep == 0:
            procs = s.summary(steps + warmup)
    rates = [r["steps_per_s"] for r in runs if r.get("steps_per_s")]
    cmd = py(RING) + ["--inprocess", "--size", str(RING_SIZE), "--steps", str(steps), "--warmup", str(warmup)]
    res = run_json(cmd, domain + 1, work / "ring_ip.json", 90)
    return {
        "ring": f"{RING_SIZE} processes ring0 -> ring1 -> ring2 -> ring0, one node each, one rosgraph_msgs/Clock "
        "per hop, QoS usvuav_msgs_py.qos.LOOP, EventsExecutor spin_once, callback republishes",
        "steps_per_s": statistics.median(rates) if rates else None,
        "steps_per_s_min": min(rates) if rates else None,
        "steps_per_s_max": max(rates) if rates else None,
        "repeats": repeats,
        "steps": steps,
        "warmup_steps": warmup,
        "hop_us": 1e6 / statistics.median(rates) / RING_SIZE if rates else None,
        "processes": procs,
        "other_load_cores": max((o for o in other if o is not None), default=None),
        "one_process": {
            "ring": f"the same {RING_SIZE} nodes in one process, one EventsExecutor",
            "steps_per_s": res["json"].get("steps_per_s"),
            "peak_rss_mb": res["processes"].get("ring_one_process", {}).get("peak_rss_mb"),
            "other_load_cores": res["other_load_cores"],
        },
    }


def main(argv=None) -> None:
    """``--node I``: node I of the ring (what measure_floor starts, one process per node);
    ``--inprocess``: the whole ring in this process."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m usvuav_sim.bench.ring")
    ap.add_argument("--node", type=int, help="run this node of the ring")
    ap.add_argument("--inprocess", action="store_true", help="run every node of the ring in this process")
    ap.add_argument("--size", type=int, default=RING_SIZE, help="nodes in the ring")
    ap.add_argument("--steps", type=int, default=3000, help="round trips timed")
    ap.add_argument("--warmup", type=int, default=200, help="round trips before them, untimed")
    args = ap.parse_args(argv)
    if args.node is not None:
        sys.exit(ring_node(args.node, args.size, args.steps + args.warmup, args.warmup, 90.0))
    if args.inprocess:
        sys.exit(ring_inprocess(args.size, args.steps + args.warmup, args.warmup, 90.0))
    ap.error("--node I or --inprocess")


if __name__ == "__main__":
    main()
