"""`usvuav-replay BAG`: play a rosbag2 bag back onto ROS topics, as `ros2 bag play` does.

- Reads MCAP or sqlite3 bags with rosbags (a bag recorded by our recorder, or
  any rosbag2 bag) and republishes each message on its recorded topic, as raw
  CDR bytes (rclpy's ``Publisher.publish`` takes ``bytes`` and publishes them
  without deserialising), so a subscriber gets byte for byte what was recorded.
- Timing: message k goes out at ``wall_start + (log_time_k - bag_start) / rate``
  (log time minus the bag's start, plus --start-offset). /clock is a topic of
  our bags and is replayed like any other, so nodes with ``use_sim_time`` follow
  the replayed sim time.
- QoS (REPLAY_QOS): reliable + transient-local, keep-last 100, the policies of
  our loop (usvuav_msgs_py.qos.LOOP). Reliable and transient-local publishers
  match every subscriber (reliable or best-effort, volatile or transient-local);
  a transient-local subscriber that matches late still gets the last 100
  messages of each topic. The QoS recorded in the bag is not used (our bags
  store none).
- --wait-for-subscriber holds the start until the topic (default: any replayed
  topic) has a subscriber, at most --timeout seconds (exit 1 otherwise).
- Ctrl-C and SIGTERM stop the replay between two messages: exit 0, no traceback.
- Publishes on the ROS_DOMAIN_ID of the environment.
"""

from __future__ import annotations

import argparse
import importlib
import math
import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from usvuav_sim.bag.info import BagError, open_reader

NS_PER_S = 1_000_000_000

REPLAY_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)


class SubscriberTimeout(Exception):
    """No subscriber appeared within the timeout of --wait-for-subscriber."""


@dataclass
class ReplayResult:
    published: int = 0  # messages published, all passes
    per_topic: dict = field(default_factory=dict)  # topic -> messages published
    passes: int = 0  # passes over the bag started (more than one with loop)
    wall_s: float = 0.0  # wall time from the start of the first pass to the last message
    span_s: float = 0.0  # log-time span of one pass [s] (bag end - start - offset)
    interrupted: bool = False  # stopped by stop_event / shutdown before the end
    skipped_topics: list = field(default_factory=list)  # topics whose type could not be imported


def msg_class(type_name: str):
    """rclpy message class of ``pkg/msg/Name`` (also accepts ``pkg/Name``)."""
    parts = type_name.split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3:
        raise ImportError(f"not a message type name: {type_name!r}")
    pkg, kind, name = parts
    module = importlib.import_module(f"{pkg}.{kind}")
    try:
        return getattr(module, name)
    except AttributeError:
        raise ImportError(f"{pkg}.{kind} has no type {name}") from None


def _wait_targets(wait_for_subscriber, pubs: dict) -> tuple[list, bool]:
    """(publishers to watch, whether all of them need a subscriber)."""
    if wait_for_subscriber is True:
        return list(pubs.values()), False
    names = [wait_for_subscriber] if isinstance(wait_for_subscriber, str) else list(wait_for_subscriber)
    missing = [n for n in names if n not in pubs]
    if missing:
        raise BagError(f"--wait-for-subscriber: topic(s) {missing} are not replayed (replayed: {sorted(pubs)})")
    return [pubs[n] for n in names], True


def _wait_for_subscribers(pubs, need_all, timeout_s, stop_event, context, log) -> bool:
    """True when matched, False when stopped; raises SubscriberTimeout."""
    deadline = time.monotonic() + timeout_s
    names = ", ".join(p.topic_name for p in pubs) if len(pubs) <= 3 else f"{len(pubs)} replayed topics"
    if len(pubs) > 1:
        names = ("each of " if need_all else "any of ") + names
    if log:
        log(f"replay: waiting up to {timeout_s:g} s for a subscriber on {names}")
    while True:
        counts = [p.get_subscription_count() for p in pubs]
        if (all if need_all else any)(c > 0 for c in counts):
            return True
        if stop_event.is_set() or not context.ok():
            return False
        if time.monotonic() >= deadline:
            raise SubscriberTimeout(f"no subscriber on {names} within {timeout_s:g} s")
        stop_event.wait(0.02)


class _Progress:
    """One line on a terminal (refreshed), or a line per tenth of the bag otherwise."""

    def __init__(self, stream, span_s: float, rate: float):
        self.stream, self.span_s, self.rate = stream, span_s, rate
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.last_wall = 0.0
        self.last_decile = -1

    def update(self, bag_t_s: float, n: int, pass_no: int, force: bool = False) -> None:
        if self.stream is None:
            return
        now = time.monotonic()
        frac = bag_t_s / self.span_s if self.span_s > 0 else 1.0
        line = f"replay: t = {bag_t_s:8.2f} / {self.span_s:.2f} s of bag (x{self.rate:g}), {n} messages" + (
            f", pass {pass_no}" if pass_no > 1 else ""
        )
        if self.tty:
            if force or now - self.last_wall > 0.25:
                self.last_wall = now
                print("\r" + line, end="", file=self.stream, flush=True)
        elif force or int(10 * frac) > self.last_decile:
            self.last_decile = int(10 * frac)
            print(line, file=self.stream, flush=True)

    def done(self, text: str) -> None:
        if self.stream is not None:
            print(("\n" if self.tty else "") + text, file=self.stream, flush=True)


def replay(
    bag_path,
    rate: float = 1.0,
    topics=None,
    loop: bool = False,
    start_offset_s: float = 0.0,
    context=None,
    node=None,
    stop_event: threading.Event | None = None,
    wait_for_subscriber=None,
    timeout_s: float = 30.0,
    qos_profile: QoSProfile = REPLAY_QOS,
    progress=None,
    ack_timeout_s: float = 2.0,
    sink=None,
) -> ReplayResult:
    """Publish the messages of a bag with their recorded timing.

    Parameters
    ----------
    bag_path : path of a rosbag2 directory (MCAP or sqlite3) or of one .mcap / .db3 file.
    rate : playback speed factor (> 0); wall gaps are log-time gaps / rate.
    topics : topics to replay (default: every topic of the bag); unknown names raise BagError.
    loop : start again at the end, until stopped.
    start_offset_s : skip the first seconds of the bag [s of log time].
    context, node : publish from ``node``, or from a new node in ``context``, or (both None)
        from a node in a new context on the environment's ROS_DOMAIN_ID. Nothing is spun:
        replay() can run in a thread while the caller spins its own nodes in the same context.
    stop_event : threading.Event that stops the replay between two messages.
    wait_for_subscriber : None (start at once), True (until any replayed topic has a
        subscriber), a topic name, or a list of topic names (until each has one); at most
        ``timeout_s`` seconds, then SubscriberTimeout.
    qos_profile : publishers' QoS (default REPLAY_QOS).
    progress : stream for progress lines (e.g. sys.stderr) or None.
    ack_timeout_s : at the end, wait at most this long for reliable subscribers to acknowledge.
    sink : ``sink(topic, data, log_time_ns)`` is also called with each message as it is published
        (``--viz``: a `usvuav_sim.viz.bridge.FoxgloveBridge`'s ``forward``).

    Returns
    -------
    ReplayResult
    """
    _check_timing(rate, start_offset_s)
    stop_event = stop_event or threading.Event()
    log = (lambda text: print(text, file=progress, flush=True)) if progress is not None else None
    result = ReplayResult()
    out = _Publishers(sink)
    reader = open_reader(bag_path)
    try:
        classes, conns, start_ns = _selection(reader, topics, start_offset_s, result, log)
        pubs = out.open(classes, qos_profile, context, node)
        result.per_topic = {t: 0 for t in pubs}
        if wait_for_subscriber not in (None, False):
            watched, need_all = _wait_targets(wait_for_subscriber, pubs)
            if not _wait_for_subscribers(watched, need_all, timeout_s, stop_event, out.context, log):
                result.interrupted = True
                return result
        if log:
            log(
                f"replay: playing {Path(bag_path)}: {len(pubs)} topics, {result.span_s:.2f} s of bag "
                f"at rate {rate:g}" + (" (loop)" if loop else "") + f", ROS_DOMAIN_ID={out.context.get_domain_id()}"
            )
        _play(reader, conns, start_ns, out, result, rate=rate, loop=loop, stop_event=stop_event, progress=progress)
        return result
    finally:
        reader.close()
        out.close(0.2 if result.interrupted else ack_timeout_s)


def _check_timing(rate, start_offset_s) -> None:
    """ValueError unless the rate is a finite number > 0 and the start offset finite and >= 0."""
    if not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0):
        raise ValueError(f"rate must be a finite number > 0, got {rate!r}")
    if not (math.isfinite(start_offset_s) and start_offset_s >= 0):
        raise ValueError(f"start offset must be >= 0 s, got {start_offset_s!r}")


def _selection(reader, topics, start_offset_s: float, result: ReplayResult, log) -> tuple[dict, list, int]:
    """(message class of each replayed topic, the connections to read, start of the replay's clock [ns]);
    the topics left out into ``result.skipped_topics``, one pass's span into ``result.span_s``."""
    by_topic: dict = {}
    for c in reader.connections:
        by_topic.setdefault(c.topic, []).append(c)
    if topics is not None:
        unknown = [t for t in topics if t not in by_topic]
        if unknown:
            raise BagError(f"topic(s) {unknown} not in the bag (it has {sorted(by_topic)})")
        by_topic = {t: by_topic[t] for t in topics}
    classes = {}
    for topic, conns in by_topic.items():
        try:
            classes[topic] = msg_class(conns[0].msgtype)
        except ImportError as e:
            result.skipped_topics.append(topic)
            if log:
                log(f"replay: skipping {topic}: type {conns[0].msgtype} not importable ({e})")
    if not classes:
        raise BagError("nothing to replay: no topic with an importable message type")
    # connections of one topic with another type than the publisher's are left out
    conns = [c for t in classes for c in by_topic[t] if c.msgtype == by_topic[t][0].msgtype]
    if _first_log_time(reader, conns) is None:
        raise BagError("the selected topics have no messages")
    # as ros2 bag play: the clock of the replay starts at the bag's start, whatever the topics
    start_ns = reader.start_time + int(round(start_offset_s * NS_PER_S))
    result.span_s = max(0.0, (_last_log_time(reader, conns) - start_ns) / NS_PER_S)
    return classes, conns, start_ns


class _Publishers:
    """The replay's publishers: on the caller's node, on a node of its own in the caller's context, or
    on a node in a context of its own; ``close`` waits (bounded) for the acknowledgements, then
    releases what was made here."""

    def __init__(self, sink=None):
        self.sink = sink
        self.pubs: dict = {}
        self.node = self.context = None
        self.own_node = self.own_context = None

    def open(self, classes: dict, qos_profile: QoSProfile, context, node) -> dict:
        """A publisher per topic of ``classes`` (``{topic: message class}``); returns them by topic."""
        import rclpy

        if node is None:
            if context is None:
                self.own_context = rclpy.context.Context()
                rclpy.init(context=self.own_context, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
                context = self.own_context
            node = self.own_node = rclpy.create_node("usvuav_replay", context=context, start_parameter_services=False)
        self.node, self.context = node, node.context
        self.pubs = {t: node.create_publisher(cls, t, qos_profile) for t, cls in classes.items()}
        return self.pubs

    def publish(self, topic: str, data: bytes, t_ns: int) -> None:
        self.pubs[topic].publish(data)
        if self.sink is not None:
            self.sink(topic, data, t_ns)

    def close(self, ack_timeout_s: float) -> None:
        """Wait at most ``ack_timeout_s`` for the acknowledgements, then release the publishers, the
        node and the context made here."""
        import rclpy
        from rclpy.duration import Duration

        # give reliable subscribers the time to take the last messages, bounded
        deadline = time.monotonic() + ack_timeout_s
        for p in self.pubs.values():
            left = deadline - time.monotonic()
            if left <= 0 or self.context is None or not self.context.ok():
                break
            p.wait_for_all_acked(Duration(nanoseconds=int(left * NS_PER_S)))
        if self.own_node is not None:
            self.own_node.destroy_node()
        elif self.node is not None:
            for p in self.pubs.values():
                self.node.destroy_publisher(p)
        if self.own_context is not None:
            rclpy.try_shutdown(context=self.own_context)


def _play(
    reader,
    conns: list,
    start_ns: int,
    out: _Publishers,
    result: ReplayResult,
    *,
    rate: float,
    loop: bool,
    stop_event: threading.Event,
    progress,
) -> None:
    """Publish the messages of ``conns`` at their log times (from ``start_ns``) / ``rate``, one pass or,
    with ``loop``, pass after pass until stopped; counts, passes and wall time into ``result``."""
    context = out.context
    show = _Progress(progress, result.span_s, rate)
    wall0 = time.monotonic()
    last_publish = wall0
    while True:
        result.passes += 1
        pass_wall0 = time.monotonic()
        bag_t = 0.0
        before = result.published
        for conn, t_ns, data in reader.messages(connections=conns, start=start_ns):
            if stop_event.is_set() or not context.ok():
                result.interrupted = True
                break
            bag_t = (t_ns - start_ns) / NS_PER_S
            delay = pass_wall0 + bag_t / rate - time.monotonic()
            if delay > 0 and stop_event.wait(delay):
                result.interrupted = True
                break
            out.publish(conn.topic, bytes(data), t_ns)
            last_publish = time.monotonic()
            result.published += 1
            result.per_topic[conn.topic] += 1
            show.update(bag_t, result.published, result.passes)
        if result.interrupted or not loop or result.published == before:  # an empty pass ends a loop
            break
    result.wall_s = last_publish - wall0
    if show.tty:
        show.update(bag_t, result.published, result.passes, force=True)
    show.done(
        f"replay: {'stopped' if result.interrupted else 'done'}: {result.published} messages "
        f"in {result.wall_s:.2f} s wall"
    )


def _first_log_time(reader, conns) -> int | None:
    for _, t_ns, _ in reader.messages(connections=conns):
        return t_ns
    return None


def _last_log_time(reader, conns) -> int:
    """Last log time of the selected connections (metadata end for the whole bag, else a scan)."""
    if {c.topic for c in conns} == {c.topic for c in reader.connections}:
        end = reader.end_time  # rosbags: one past the last message, or the last one for sqlite3 files
        last = None
        for _, t_ns, _ in reader.messages(connections=conns, start=max(0, end - 1)):
            last = t_ns
        if last is not None:
            return last
    last = 0
    for _, t_ns, _ in reader.messages(connections=conns):
        last = max(last, t_ns)
    return last


def serve_bag_topics(bag_path, host: str, port: int, topics=None):
    """A Foxglove server for the topics of a bag (the latched ones and /clock found by name)."""
    from usvuav_sim.viz.bridge import LATCHED_NAMES, FoxgloveBridge

    reader = open_reader(bag_path)
    try:
        types = {c.topic: c.msgtype for c in reader.connections if topics is None or c.topic in topics}
    finally:
        reader.close()
    clock = next((t for t in types if t.rsplit("/", 1)[-1] == "clock"), None)
    latched = [t for t in types if any(t.endswith("/" + n) for n in LATCHED_NAMES)]
    return FoxgloveBridge(types, host, port, clock_topic=clock, latched=latched, name="usvuav-replay")


def parse_args(argv=None):
    ap = argparse.ArgumentParser(
        prog="usvuav-replay",
        description="Replay a rosbag2 bag (MCAP or sqlite3) onto ROS topics with its recorded timing, "
        "like `ros2 bag play`. Publishes on the environment's ROS_DOMAIN_ID.",
    )
    ap.add_argument("bag", nargs="?", type=Path, help="bag directory, or a .mcap / .db3 file")
    ap.add_argument("-r", "--rate", type=float, default=1.0, help="playback speed factor (default 1)")
    ap.add_argument("-l", "--loop", action="store_true", help="start again at the end, until stopped")
    ap.add_argument("--topics", nargs="+", metavar="T", help="replay only these topics")
    ap.add_argument("--start-offset", type=float, default=0.0, metavar="S", help="skip the first S seconds of the bag")
    ap.add_argument(
        "--wait-for-subscriber",
        nargs="?",
        const=True,
        default=None,
        metavar="TOPIC",
        help="hold the start until TOPIC (default: any replayed topic) has a subscriber",
    )
    ap.add_argument(
        "--timeout", type=float, default=30.0, metavar="S", help="bound of --wait-for-subscriber [s] (default 30)"
    )
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    from usvuav_sim.viz.bridge import add_viz_arguments

    add_viz_arguments(ap)
    args = ap.parse_args(argv)
    if args.bag is None:
        # `--topics /a /b BAG` or `--wait-for-subscriber BAG`: the option took the bag
        if isinstance(args.wait_for_subscriber, str) and Path(args.wait_for_subscriber).exists():
            args.bag, args.wait_for_subscriber = Path(args.wait_for_subscriber), True
        elif args.topics and Path(args.topics[-1]).exists():
            args.bag = Path(args.topics.pop())
        else:
            ap.error("the bag path is required")
    return args


def main(argv=None) -> None:
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    from rclpy.utilities import remove_ros_args

    from usvuav_msgs_py.runtime import stop_on_signals

    full = list(sys.argv if argv is None else ["usvuav-replay", *argv])
    args = parse_args(remove_ros_args(full)[1:])
    stop = threading.Event()
    old = stop_on_signals(stop)
    code = 0
    bridge = None
    try:
        rclpy.init(args=full, signal_handler_options=SignalHandlerOptions.NO)
        try:
            if args.viz:
                from usvuav_sim.viz.bridge import check_viz_address, open_wide_warning

                args.viz_port = check_viz_address(args.viz_host, args.viz_port)
                warning = open_wide_warning(args.viz_host)
                if warning:
                    print(f"usvuav-replay: {warning}", file=sys.stderr)
                bridge = serve_bag_topics(args.bag, args.viz_host, args.viz_port, args.topics)
                print(
                    f"usvuav-replay: Foxglove: open connection {bridge.url} (layout: config/foxglove/usvuav.json)",
                    file=sys.stderr,
                    flush=True,
                )
            replay(
                args.bag,
                rate=args.rate,
                topics=args.topics,
                loop=args.loop,
                start_offset_s=args.start_offset,
                stop_event=stop,
                wait_for_subscriber=args.wait_for_subscriber,
                timeout_s=args.timeout,
                context=rclpy.get_default_context(),
                progress=None if args.quiet else sys.stderr,
                sink=bridge.forward if bridge is not None else None,
            )
        except (BagError, ValueError) as e:
            print(f"usvuav-replay: {e}", file=sys.stderr)
            code = 2
        except RuntimeError as e:  # foxglove-sdk could not serve (the port taken since the check)
            print(f"usvuav-replay: --viz: {e}", file=sys.stderr)
            code = 2
        except SubscriberTimeout as e:
            print(f"usvuav-replay: {e}", file=sys.stderr)
            code = 1
        except KeyboardInterrupt:
            pass
    finally:
        if bridge is not None:
            bridge.close()
        rclpy.try_shutdown()
        for s, h in old.items():
            signal.signal(s, h)
    sys.exit(code)


if __name__ == "__main__":
    main()
