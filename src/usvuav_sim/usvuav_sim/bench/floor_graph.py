"""The floor of the full system (``bench.sh``'s ``floor_graph`` block): the real nodes' topic graph,
traced, and the same graph run by processes whose callbacks only forward bytes.

1. :func:`trace_nodes` runs the real nodes (``node_list.NODES``, the classes the launcher starts)
   in one process on DDS for a short run and logs every endpoint they create (topic, type, QoS,
   raw or not), every publication (its serialized bytes, its stamp, and the subscription callback
   it was published from, if any) and every delivery.
2. :func:`topic_graph` (pure) turns that log into the graph of the steady state: per node its
   publications per step (every step, or every N steps at a phase: the /diagnostics) with the
   bytes of one real message each, its deliveries per step, and its step rule, read from the
   trace: a node whose outputs come out of the callbacks of different inputs, one input each,
   passes them through (the link); one that publishes a step's outputs together joins its
   every-step inputs (the plant, the guidance, the controllers); one without outputs is a sink
   (the recorder). ``lead``
   is how many steps an output's stamp is ahead of its inputs' (the plant steps to k+1 on the
   commands of k; the guidance works one step ahead).
3. :func:`floor_node` is one node of that graph in its own process: the same publishers and
   raw subscriptions with the same QoS, the same publications per step in the same order, in
   lock-step by counting deliveries per topic (the real nodes match stamps); no models, no
   control, no decoding, no bag. With ``--work-us`` a node also spends that much CPU a step where
   the real one computes: bench.sh's floor graph "with the cores", the ceiling of the full
   system's ratio to the floor graph (the paper's arithmetic costs what it costs, wrapped in no
   code at all). With ``--io`` as well it handles its messages as our nodes must: every delivery
   decoded, every publication encoded from its values, the recorder's written to an MCAP bag
   (bench.sh's "bare nodes").

Left out: endpoints that carry nothing in the steady state (the recorder's status, the guidance's
/diagnostics on rejected messages, its clean-start subscriptions to the ship's first state) and the
launcher's own process (its progress subscription to /diagnostics: one message per second of sim
time).
"""

from __future__ import annotations

import json
import os
import shutil
import struct
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

from usvuav_msgs_py import cdr

# the real recorder lowers its priority (recorder_node.main): the floor's does the same, so that
# the two differ only in what the callbacks do
NICE = {"recorder": 10}


# ============================================================ tracing the real nodes


def _type_name(msg_type) -> str:
    """'geometry_msgs/msg/PoseStamped' of a message class."""
    return f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"


def _qos_dict(q) -> dict:
    return {
        "history": q.history.name,
        "depth": q.depth,
        "reliability": q.reliability.name,
        "durability": q.durability.name,
    }


class TraceLog:
    """What the traced nodes did: endpoints, publications, deliveries (stamps in ns)."""

    def __init__(self):
        self.endpoints: list = []  # {node, kind, topic, type, qos, raw}
        self.publications: list = []  # (node, topic, stamp_ns, size, trigger (topic, stamp_ns) or None)
        self.deliveries: list = []  # (node, topic, stamp_ns)
        self.sample: dict = {}  # (node, topic) -> the bytes of its latest publication
        self.current: dict = {}  # node -> (topic, stamp_ns) of the callback running now


def _traced(cls, log: TraceLog):
    """``cls`` with every publisher and subscription it creates logged into ``log``."""
    from rclpy.serialization import serialize_message

    from usvuav_msgs_py.cdr import log_time_ns

    def stamp_ns(type_name: str, data: bytes) -> int:
        """The message's own time (a MarkerArray's is its first marker's), -1 when it has none."""
        t = log_time_ns(type_name, data)
        return -1 if t is None else t

    def create_publisher(self, msg_type, topic, qos_profile, *args, **kwargs):
        pub = super(sub, self).create_publisher(msg_type, topic, qos_profile, *args, **kwargs)
        node, name, publish = self.get_name(), pub.topic_name, pub.publish
        type_name = _type_name(msg_type)
        log.endpoints.append(
            {
                "node": node,
                "kind": "pub",
                "topic": name,
                "type": type_name,
                "qos": _qos_dict(pub.qos_profile),
                "raw": True,
            }
        )

        def traced_publish(msg):
            data = msg if isinstance(msg, bytes) else serialize_message(msg)
            log.publications.append((node, name, stamp_ns(type_name, data), len(data), log.current.get(node)))
            log.sample[(node, name)] = data
            publish(msg)

        pub.publish = traced_publish
        return pub

    def create_subscription(self, msg_type, topic, callback, qos_profile, *args, raw: bool = False, **kwargs):
        node, name = self.get_name(), self.resolve_topic_name(topic)
        type_name = _type_name(msg_type)

        def traced_callback(msg):
            t = stamp_ns(type_name, msg if raw else serialize_message(msg))
            log.deliveries.append((node, name, t))
            log.current[node] = (name, t)
            try:
                callback(msg)
            finally:
                log.current.pop(node, None)

        s = super(sub, self).create_subscription(
            msg_type, topic, traced_callback, qos_profile, *args, raw=raw, **kwargs
        )
        log.endpoints.append(
            {
                "node": node,
                "kind": "sub",
                "topic": s.topic_name,
                "type": _type_name(msg_type),
                "qos": _qos_dict(s.qos_profile),
                "raw": raw,
            }
        )
        return s

    sub = type(
        cls.__name__,
        (cls,),
        {
            "create_publisher": create_publisher,
            "create_subscription": create_subscription,
            "__module__": cls.__module__,
        },
    )
    return sub


def trace_nodes(cfg: dict, steps: int, wall_limit_s: float = 120.0) -> dict:
    """Run the nodes of ``cfg`` (validated config) in this process, on DDS, for ``steps`` steps and
    return the trace: {dt_ns, steps, nodes, endpoints, publications, deliveries, samples (hex)}."""
    import importlib

    import rclpy
    from rclpy.context import Context
    from rclpy.logging import LoggingSeverity, get_logger
    from rclpy.parameter import Parameter
    from rclpy.signals import SignalHandlerOptions

    from usvuav_msgs_py.runtime import make_executor
    from usvuav_sim.run.node_list import MODULES, NODE_CLASSES, nodes_for

    names = [n for n, _ in nodes_for(cfg)]
    work = Path(tempfile.mkdtemp(prefix="usvuav-trace-"))
    params = {n: dict(cfg[n]) for n in names}
    params["recorder"]["bag_path"] = str(work / "bag")
    params["plant"]["wait_for_nodes"] = [n for n in names if n != "plant"]
    params["plant"]["max_steps"] = steps
    log = TraceLog()
    ctx = Context()
    rclpy.init(args=[], context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    nodes = {}
    try:
        for n in names:
            get_logger(n).set_level(LoggingSeverity.WARN)  # (the trace's output is its JSON)
            cls = _traced(getattr(importlib.import_module(MODULES[n]), NODE_CLASSES[n]), log)
            nodes[n] = cls(context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in params[n].items()])
        ex = make_executor(ctx)
        for node in nodes.values():
            ex.add_node(node)
        ticks = [node.tick for node in nodes.values() if hasattr(node, "tick")]
        plant = nodes["plant"]
        deadline = time.monotonic() + wall_limit_s
        while not plant.done and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
            for tick in ticks:
                tick()
        if not plant.done:
            raise RuntimeError(f"the traced run did not end within {wall_limit_s:g} s (at step {plant.k})")
    finally:
        if "recorder" in nodes:
            nodes["recorder"].close()
        for node in nodes.values():
            node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        shutil.rmtree(work, ignore_errors=True)
    return {
        "dt_ns": int(round(cfg["plant"]["control_period_s"] * 1e9)),
        "steps": steps,
        "nodes": names,
        "endpoints": log.endpoints,
        "publications": log.publications,
        "deliveries": log.deliveries,
        "samples": {f"{n} {t}": d.hex() for (n, t), d in log.sample.items()},
    }


# ============================================================ the graph of the steady state


def _cadence(steps: list, first: int, n: int, what: str) -> tuple[int, int]:
    """(every, phase) of the steps ``steps`` seen in the window first..first+n-1: every step, or
    every N steps at one phase; anything else is not a lock-step pattern."""
    c = len(steps)
    if c == n and sorted(steps) == list(range(first, first + n)):
        return 1, 0
    every = n // c if c and n % c == 0 else 0
    if every < 2 or len({k % every for k in steps}) != 1 or len(set(steps)) != c:
        raise ValueError(f"{what}: {c} messages in {n} steps, not every step nor every N steps")
    return every, steps[0] % every


def topic_graph(trace: dict, first: int, last: int) -> dict:
    """The graph of the traced steady state, steps ``first``..``last - 1`` (by the messages' stamps).

    Returns {nodes: {name: {rule, lead, inputs, outputs, passes}}, topics, clock_owner, totals}, where
    an input is {topic, type, qos, every (1: one message every step, else 0), per_step} and an
    output {topic, type, qos, every, phase} (published at the steps k with k % every == phase) with
    the ``data`` (hex) and ``size`` of a real message; ``passes`` maps an input topic to the outputs published from its
    callback (rule "pass"); ``totals`` counts the publications and deliveries per step (every-step
    topics) and, apart, those of the periodic ones.
    """
    dt, n = trace["dt_ns"], last - first
    inside = range(first, last)
    pubs, subs, trig = {}, {}, {}
    for node, topic, t, _, trigger in trace["publications"]:
        if t // dt in inside:
            pubs.setdefault((node, topic), []).append(t // dt)
            trig.setdefault((node, topic), set()).add(
                None if trigger is None else (trigger[0], t // dt - trigger[1] // dt)
            )
    for node, topic, t in trace["deliveries"]:
        if t // dt in inside:
            subs.setdefault((node, topic), []).append(t // dt)
    ends = {(e["node"], e["kind"], e["topic"]): e for e in trace["endpoints"]}
    graph = {}
    for name in trace["nodes"]:
        # an input is every-step (one message a step) or not (e.g. /diagnostics from several publishers)
        inputs = [
            dict(ends[(name, "sub", t)], every=int(sorted(s) == list(inside)), per_step=len(s) / n)
            for (nd, t), s in subs.items()
            if nd == name
        ]
        outputs = []
        for (nd, t), s in pubs.items():
            if nd == name:
                every, phase = _cadence(s, first, n, f"{name} -> {t}")
                data = trace["samples"][f"{name} {t}"]
                outputs.append(
                    dict(
                        ends[(name, "pub", t)],
                        every=every,
                        phase=phase,
                        data=data,
                        size=len(data) // 2,
                        first_seen=min(
                            i
                            for i, p in enumerate(trace["publications"])
                            if p[0] == name and p[1] == t and p[2] // dt == first + n // 2
                        )
                        if every == 1
                        else 0,
                    )
                )
        outputs.sort(key=lambda o: (o["every"] != 1, o["first_seen"]))  # the real order within a step
        graph[name] = _step_rule(name, inputs, outputs, {o["topic"]: trig[(name, o["topic"])] for o in outputs})
    topics_ = {}  # topic -> {type, publishers: {node: {size, every}}, subscribers}
    for name, g in graph.items():
        for o in g["outputs"]:
            topics_.setdefault(o["topic"], {"type": o["type"], "publishers": {}, "subscribers": []})["publishers"][
                name
            ] = {"size": o["size"], "every": o["every"]}
    for name, g in graph.items():
        for i in g["inputs"]:
            topics_[i["topic"]]["subscribers"].append(name)
    per_step = [o for g in graph.values() for o in g["outputs"] if o["every"] == 1]
    periodic = [o for g in graph.values() for o in g["outputs"] if o["every"] > 1]
    ins = [i for g in graph.values() for i in g["inputs"]]
    clock = [o["topic"] for g in graph.values() for o in g["outputs"] if o["type"] == "rosgraph_msgs/msg/Clock"]
    return {
        "nodes": graph,
        "topics": dict(sorted(topics_.items())),
        "window": [first, last],
        "clock_owner": next(iter(topics_[clock[0]]["publishers"])) if clock else None,
        "totals": {
            "publications_per_step": len(per_step),
            "deliveries_per_step": sum(i["every"] == 1 for i in ins),
            "periodic_publications_per_step": round(sum(1 / o["every"] for o in periodic), 4),
            "periodic_deliveries_per_step": round(sum(i["per_step"] for i in ins if i["every"] != 1), 4),
            "bytes_per_step": sum(o["size"] for o in per_step),
        },
    }


def _step_rule(name: str, inputs: list, outputs: list, triggers: dict) -> dict:
    """A node's rule from what triggered its outputs in the trace (see the module docstring)."""
    for o in outputs:
        o.pop("first_seen")
    if not outputs:
        return {"rule": "sink", "lead": 0, "inputs": inputs, "outputs": [], "passes": {}}
    if any(None in tr for tr in triggers.values()):
        raise ValueError(f"{name}: an output published outside a subscription callback in the steady state")
    leads = {lead for tr in triggers.values() for _, lead in tr}
    if len(leads) != 1:
        raise ValueError(f"{name}: outputs at different leads {sorted(leads)} over their inputs")
    fed_by = {t: {topic for topic, _ in tr} for t, tr in triggers.items()}
    per_step_out = [o["topic"] for o in outputs if o["every"] == 1]
    # a join publishes a step's outputs from one callback (the last input in), so outputs from the
    # callbacks of different inputs, one input each, are passed through
    if all(len(fed_by[t]) == 1 for t in per_step_out) and len(set().union(*(fed_by[t] for t in per_step_out))) > 1:
        passes = {}
        for o in outputs:
            passes.setdefault(sorted(fed_by[o["topic"]])[0], []).append(o["topic"])
        return {"rule": "pass", "lead": leads.pop(), "inputs": inputs, "outputs": outputs, "passes": passes}
    return {"rule": "join", "lead": leads.pop(), "inputs": inputs, "outputs": outputs, "passes": {}}


# ============================================================ one node of the floor graph


def _qos(d: dict):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy[d["history"]],
        depth=d["depth"],
        reliability=ReliabilityPolicy[d["reliability"]],
        durability=DurabilityPolicy[d["durability"]],
    )


# what a node must do with a message of each type it takes (``--io``): the real nodes' decoders
_DECODE = {
    "geometry_msgs/msg/PoseStamped": lambda d: cdr.decode(d, 7),
    "geometry_msgs/msg/TwistStamped": lambda d: cdr.decode(d, 6),
    "geometry_msgs/msg/WrenchStamped": lambda d: cdr.decode(d, 6),
    "rosgraph_msgs/msg/Clock": cdr.stamp_ns,
    "diagnostic_msgs/msg/DiagnosticArray": cdr.decode_diagnostics,
}


# the stamped types of the graph: a header and this many float64 (cdr's layout)
_STAMPED_DOUBLES = {
    "geometry_msgs/msg/PoseStamped": 7,
    "geometry_msgs/msg/TwistStamped": 6,
    "geometry_msgs/msg/WrenchStamped": 6,
    "geometry_msgs/msg/Vector3Stamped": 3,
}


def io_codec(type_name: str, data: bytes):
    """``--io``: the encoder of a published topic, step stamp (ns) -> bytes, made from one real
    message's bytes: its frame and values packed again with the real nodes' encoders (a type with
    no encoder of ours keeps its bytes)."""
    if type_name == "rosgraph_msgs/msg/Clock":
        return cdr.encode_clock
    if type_name == "diagnostic_msgs/msg/DiagnosticArray":
        _, name, values = cdr.decode_diagnostics(data)
        return lambda t: cdr.encode_diagnostics(t, name, values)
    if type_name in _STAMPED_DOUBLES:
        m = cdr.decode(data, _STAMPED_DOUBLES[type_name])
        return lambda t: cdr.encode(t, m.frame, m.v)
    return lambda t: data


def io_encoders(g: dict) -> dict:
    """``--io``'s encoders of one node of the graph (topic -> step stamp -> bytes), checked: each
    must give its traced message's bytes back, and a node that is not the sink must have a decoder
    for every input. Raises ValueError naming the topic otherwise (bench.sh checks every node once,
    before it starts the bare nodes)."""
    encode = {}
    for o in g["outputs"]:
        data = bytes.fromhex(o["data"])
        t = cdr.log_time_ns(o["type"], data)
        try:
            encode[o["topic"]] = io_codec(o["type"], data)
            same = t is not None and encode[o["topic"]](t) == data
        except struct.error:  # bytes that are not the layout of their type
            same = False
        if not same:
            raise ValueError(f"--io: {o['topic']} ({o['type']}) does not encode to its traced bytes")
    missing = [i for i in g["inputs"] if i["type"] not in _DECODE]
    if missing and g["rule"] != "sink":
        raise ValueError("--io: no decoder for " + ", ".join(f"{i['topic']} ({i['type']})" for i in missing))
    return encode


def _msg_class(type_name: str):
    import importlib

    pkg, _, cls = type_name.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), cls)


def burn_cpu(us: float) -> None:
    """Spend ``us`` microseconds of this thread's CPU time (the arithmetic of a core, without the core)."""
    end = time.thread_time_ns() + int(us * 1000)
    while time.thread_time_ns() < end:
        pass


def _renice(name: str) -> None:
    """Lower this process's priority as the real node of that name does (``NICE``)."""
    if name in NICE:
        try:
            os.nice(NICE[name])
        except OSError:
            pass


def _lockstep(
    g: dict, pubs: dict, steps: int, warmup: int, owner: bool, work_us: float, io: bool, encode: dict
) -> SimpleNamespace:
    """One floor node's lock-step: its counters and its callbacks, plain closures over them (a message
    costs the node these calls and no more). ``on_message(topic)``: the raw subscription callback of
    that input; ``step_outputs(k)``: step k's outputs, published; ``set_bag(writer)``: what the sink
    writes its inputs to (``--io``), closed by ``close_bag()``; ``got``, ``published``: the counts per
    topic; ``steady``: the every-step inputs; ``st``: the owner's t0 and t1 (unix times of the timed
    part); ``types``: the inputs' types."""
    data = {o["topic"]: bytes.fromhex(o["data"]) for o in g["outputs"]}
    every = {o["topic"]: (o["every"], o["phase"]) for o in g["outputs"]}
    published = dict.fromkeys(pubs, 0)
    got = {i["topic"]: 0 for i in g["inputs"]}
    steady = [i["topic"] for i in g["inputs"] if i["every"] == 1]
    st = {"next": 0, "t0": None, "t1": None, "clock": 0}
    types = {i["topic"]: i["type"] for i in g["inputs"]}
    dt_ns = 100_000_000
    bag = None

    def publish(topic: str, k: int) -> None:
        e, phase = every[topic]
        if k % e == phase:
            pubs[topic].publish(encode[topic](k * dt_ns) if io else data[topic])
            published[topic] += 1

    def step_outputs(k: int) -> None:  # the outputs of step k, in the real order
        if k < steps + g["lead"] and not (owner and k >= steps):
            for topic in pubs:
                publish(topic, k)

    def on_message(topic: str):
        passes = g["passes"].get(topic, ())

        decode = _DECODE.get(types[topic])
        log_type = types[topic]

        def cb(_data: bytes) -> None:
            got[topic] += 1
            if bag is not None:
                t = cdr.log_time_ns(log_type, _data)
                if t is None:
                    t = st["clock"]
                elif log_type == "rosgraph_msgs/msg/Clock":
                    st["clock"] = t
                bag.write(topic, t, _data)
            elif io:
                decode(_data)
            if work_us and g["rule"] != "join" and topic in steady:  # a step's work over its every-step
                burn_cpu(work_us / len(steady))  # inputs, before what it forwards (the link quantizes first)
            for out in passes:  # pass-through: one output per input message, same step
                publish(out, got[topic] - 1 + g["lead"])
            if g["rule"] != "join":
                return
            while st["next"] < steps and all(got[t] > st["next"] for t in steady):
                k = st["next"]
                if owner and k == warmup:
                    st["t0"] = time.time()
                if owner and k == steps - 1:
                    st["t1"] = time.time()
                if work_us:
                    burn_cpu(work_us)
                step_outputs(k + g["lead"])
                st["next"] = k + 1

        return cb

    def set_bag(writer) -> None:
        nonlocal bag
        bag = writer

    def close_bag() -> None:
        if bag is not None:
            bag.close()

    return SimpleNamespace(
        on_message=on_message,
        step_outputs=step_outputs,
        set_bag=set_bag,
        close_bag=close_bag,
        got=got,
        published=published,
        steady=steady,
        st=st,
        types=types,
    )


def _sink_bag(g: dict, io: bool, bag_dir: Path | None) -> tuple:
    """``--io``'s sink, the recorder (every message stamped and written, as recorder_node does): (its
    writer class, the path of its bag, the temporary folder made for it or None); (None, None, None)
    for any other node."""
    if not (io and g["rule"] == "sink"):
        return None, None, None
    from usvuav_sim.bag.writer import BagWriter

    own_dir = None
    if bag_dir is None:
        bag_dir = own_dir = Path(tempfile.mkdtemp(prefix="usvuav-floor-bag-"))
    return BagWriter, Path(bag_dir) / f"floor_bag_{os.getpid()}", own_dir


def _await_graph(node, ex, graph: dict, pubs: dict, subs: list, deadline: float) -> None:
    """The clock owner's start (the plant's): every node up and this node's endpoints matched, then
    0.5 s more for discovery to settle."""
    names = set(graph["nodes"])
    want_subs = {t: len(graph["topics"][t]["subscribers"]) for t in pubs}
    while time.monotonic() < deadline and not (
        names <= set(node.get_node_names())
        and all(pubs[t].get_subscription_count() >= want_subs[t] for t in pubs)
        and all(s.get_publisher_count() >= 1 for s in subs)
    ):
        ex.spin_once(timeout_sec=0.05)
    t_settle = time.monotonic() + 0.5
    while time.monotonic() < t_settle:
        ex.spin_once(timeout_sec=0.05)


def _await_acks(pubs: dict, deadline: float) -> None:
    """Every reader has what was sent before the participant goes (as runtime.run_node waits)."""
    from rclpy.duration import Duration

    for pub in pubs.values():
        left = deadline - time.monotonic()
        if left <= 0 or not pub.wait_for_all_acked(Duration(seconds=left)):
            break


def _report(name: str, loop: SimpleNamespace, steps: int, warmup: int, owner: bool) -> int:
    """Print the node's JSON line (see :func:`floor_node`); 0 if every every-step input came whole
    (and, for the clock owner, the timed part was timed), else 1."""
    st = loop.st
    done = all(loop.got[t] >= steps for t in loop.steady)
    out = {"node": name, "done": done, "published": loop.published, "delivered": loop.got}
    if owner:
        ok = st["t0"] is not None and st["t1"] is not None
        timed = steps - 1 - warmup
        out.update(
            timed_steps=timed, t0=st["t0"], t1=st["t1"], steps_per_s=timed / (st["t1"] - st["t0"]) if ok else None
        )
        done = done and ok
    print(json.dumps(out), flush=True)
    return 0 if done else 1


def floor_node(
    name: str,
    graph: dict,
    steps: int,
    warmup: int,
    timeout: float,
    work_us: float = 0.0,
    io: bool = False,
    bag_dir: Path | None = None,
) -> int:
    """Node ``name`` of ``graph`` (:func:`topic_graph`) in this process, for ``steps`` steps (the
    first ``warmup`` untimed); prints one JSON line: what it published and was delivered per topic
    and, for the clock owner, the timed steps per second (unix times t0, t1 of the timed part).

    ``work_us``: CPU microseconds of work a step (:func:`burn_cpu`), where the real node computes:
    a joining node before it publishes the step's outputs, another one spread over its every-step
    inputs (bench.sh's floor graph with the cores' arithmetic). ``io``: what any node of ours must do
    with its messages, done as the real nodes do it: each delivery decoded (the sink: stamped and
    written to an MCAP bag by `BagWriter`), each publication encoded from its values
    (:func:`io_encoders`, checked before anything starts). The sink's bag goes into ``bag_dir`` (a
    temporary folder of its own if None) and is removed at the end."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from usvuav_msgs_py.runtime import make_executor

    _renice(name)
    g = graph["nodes"][name]
    owner = name == graph["clock_owner"]
    encode = io_encoders(g) if io else {}  # (before rclpy: a graph --io cannot replay fails here)
    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(name)
    pubs = {o["topic"]: node.create_publisher(_msg_class(o["type"]), o["topic"], _qos(o["qos"])) for o in g["outputs"]}
    loop = _lockstep(g, pubs, steps, warmup, owner, work_us, io, encode)
    writer, bag_path, own_dir = _sink_bag(g, io, bag_dir)
    subs = [
        node.create_subscription(
            _msg_class(i["type"]), i["topic"], loop.on_message(i["topic"]), _qos(i["qos"]), raw=True
        )
        for i in g["inputs"]
    ]
    ex = make_executor()
    ex.add_node(node)
    deadline = time.monotonic() + timeout
    code = 0
    try:
        if bag_path is not None:
            bag_path.parent.mkdir(parents=True, exist_ok=True)
            loop.set_bag(writer(bag_path, loop.types))
        if g["lead"] and not owner:  # ahead of the loop: its step-0 outputs at once (the guidance's constructor)
            loop.step_outputs(0)
        if owner:  # every node up and this node's endpoints matched, then let discovery settle (the plant)
            _await_graph(node, ex, graph, pubs, subs, deadline)
            loop.step_outputs(0)
        while time.monotonic() < deadline and not all(loop.got[t] >= steps for t in loop.steady):
            ex.spin_once(timeout_sec=0.1)
        _await_acks(pubs, deadline)
        code = _report(name, loop, steps, warmup, owner)
    finally:
        try:
            loop.close_bag()
        finally:
            if bag_path is not None:  # the bag alone (a folder of its own, named by this process), and
                shutil.rmtree(own_dir or bag_path, ignore_errors=True)  # the temporary folder made for it
            node.destroy_node()
            rclpy.try_shutdown()
    return code


def delivered_per_step(results: list, graph: dict, steps: int) -> dict:
    """Publications and deliveries per step the floor nodes counted, on the every-step topics,
    each capped at ``steps`` (a node one step ahead sends one more): exactly the graph's totals
    when every message of every step reached every subscriber."""
    every = {(n, i["topic"]): i["every"] for n, g in graph["nodes"].items() for i in g["inputs"]}
    every_out = {(n, o["topic"]): o["every"] for n, g in graph["nodes"].items() for o in g["outputs"]}
    d = sum(min(c, steps) for r in results for t, c in r["delivered"].items() if every[(r["node"], t)] == 1)
    p = sum(min(c, steps) for r in results for t, c in r["published"].items() if every_out[(r["node"], t)] == 1)
    return {"publications_per_step": p / steps, "deliveries_per_step": d / steps}


def main(argv=None) -> None:
    """``--trace SCENARIO``: the graph of its nodes as one JSON line; ``--node NAME --graph FILE``:
    that node of the floor graph (what bench.sh starts, one process per node)."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m usvuav_sim.bench.floor_graph")
    ap.add_argument("--trace", metavar="SCENARIO", help="trace the real nodes of this scenario, print the graph")
    ap.add_argument("--seed", type=int)
    ap.add_argument("--trace-steps", type=int, default=230, help="steps of the traced run (window: 10 .. N - 20)")
    ap.add_argument("--node", help="run this node of the floor graph --graph")
    ap.add_argument("--graph", type=Path, help="the graph (JSON, from --trace)")
    ap.add_argument("--steps", type=int, default=3200, help="lock-step steps of the floor graph")
    ap.add_argument("--warmup", type=int, default=200, help="of which untimed")
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument(
        "--io", action="store_true", help="decode what this node takes, encode what it sends, write the bag (the sink)"
    )
    ap.add_argument(
        "--bag-dir",
        type=Path,
        help="with --io, the sink's bag goes into this folder (the bag removed at the end, the folder left)",
    )
    ap.add_argument(
        "--work-us",
        type=float,
        default=0.0,
        help="CPU microseconds a step this node spends where the real one computes",
    )
    args = ap.parse_args(argv)
    if args.node:
        graph = json.loads(args.graph.read_text().strip().splitlines()[-1])
        sys.exit(
            floor_node(args.node, graph, args.steps, args.warmup, args.timeout, args.work_us, args.io, args.bag_dir)
        )
    if not args.trace:
        ap.error("--trace SCENARIO or --node NAME --graph FILE")
    from usvuav_sim.run.system import load_system_config

    cfg = load_system_config(args.trace, {"/**": {"seed": args.seed}} if args.seed is not None else None)
    trace = trace_nodes(cfg, args.trace_steps)
    print(json.dumps(topic_graph(trace, 10, args.trace_steps - 20)), flush=True)


if __name__ == "__main__":
    main()
