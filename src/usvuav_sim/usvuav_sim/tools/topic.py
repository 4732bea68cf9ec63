"""`usvuav-topic`: the verbs of `ros2 topic` (not installable from pip) for our system.

    usvuav-topic list [-t]
    usvuav-topic echo TOPIC [--once] [-n N] [--csv] [--timeout S]
    usvuav-topic hz TOPIC [--window N] [--duration S]
    usvuav-topic info TOPIC [-v]

- Discovery takes time: every verb polls the ROS graph for up to --timeout
  seconds (default 5) instead of judging on the first look, and exits 1 with a
  message naming the topic and the ROS_DOMAIN_ID when the topic never shows up.
- echo and hz subscribe with the type the graph reports for the topic, and a QoS
  the publishers are compatible with: reliable when every publisher is
  reliable (ours are reliable and transient-local), best-effort otherwise;
  volatile (new messages only) unless --transient-local asks for the
  publishers' history too.
- One fresh rclpy context per run, on the environment's ROS_DOMAIN_ID, spun
  with EventsExecutor.spin_once; Ctrl-C / SIGTERM end the verb cleanly (exit 0;
  hz prints its last statistics).
"""

from __future__ import annotations

import argparse
import array
import csv
import io
import math
import os
import re
import signal
import statistics
import sys
import threading
import time
from collections import deque

DEFAULT_TIMEOUT_S = 5.0
TRUNCATE = 128  # like ros2 topic echo: longer strings and arrays are cut


# ------------------------------------------------------------------ formatting (pure, no rclpy)


def is_message(v) -> bool:
    return hasattr(v, "get_fields_and_field_types")


def _is_sequence(v) -> bool:
    return isinstance(v, (list, tuple, array.array)) or type(v).__name__ == "ndarray"


_PLAIN = re.compile(r"^[A-Za-z_/][A-Za-z0-9_./\- ]*$")
_YAML_WORDS = {"true", "false", "yes", "no", "on", "off", "null", "none", "~", ""}


def _str_scalar(s: str) -> str:
    """A string as a YAML scalar: plain when unambiguous, single-quoted otherwise."""
    if _PLAIN.match(s) and s.lower() not in _YAML_WORDS and s == s.strip():
        return s
    return "'" + s.replace("'", "''").replace("\n", "\\n") + "'"


def scalar_text(v, truncate: int | None = TRUNCATE) -> str:
    if hasattr(v, "dtype") and hasattr(v, "item"):  # numpy scalar
        v = v.item()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else (".nan" if math.isnan(v) else (".inf" if v > 0 else "-.inf"))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, (bytes, bytearray)):  # byte / octet fields: the number
        return str(v[0]) if len(v) == 1 else "[" + ", ".join(str(b) for b in v) + "]"
    s = str(v)
    if truncate is not None and len(s) > truncate:
        s = s[:truncate] + "..."
    return _str_scalar(s)


def message_to_yaml(msg, truncate: int | None = TRUNCATE, indent: int = 0) -> str:
    """Message as block YAML, the way `ros2 topic echo` prints it (without the --- line)."""
    return "\n".join(_yaml_lines(msg, indent, truncate))


def _yaml_lines(msg, indent: int, truncate) -> list[str]:
    pad = " " * indent
    out: list[str] = []
    for name in msg.get_fields_and_field_types():
        v = getattr(msg, name)
        if is_message(v):
            out.append(f"{pad}{name}:")
            out += _yaml_lines(v, indent + 2, truncate)
        elif _is_sequence(v):
            items = list(v)
            if not items:
                out.append(f"{pad}{name}: []")
                continue
            out.append(f"{pad}{name}:")
            cut = truncate is not None and len(items) > truncate
            for item in items[:truncate] if cut else items:
                if is_message(item):
                    sub = _yaml_lines(item, indent + 2, truncate)
                    if sub:
                        sub[0] = f"{pad}- " + sub[0][indent + 2 :]
                        out += sub
                    else:
                        out.append(f"{pad}- {{}}")
                else:
                    out.append(f"{pad}- {scalar_text(item, truncate)}")
            if cut:
                out.append(f"{pad}- '...'")
        else:
            out.append(f"{pad}{name}: {scalar_text(v, truncate)}")
    return out


def flow_text(v) -> str:
    """Compact one-line YAML of a value (for CSV cells of variable-length sequences)."""
    if is_message(v):
        return "{" + ", ".join(f"{k}: {flow_text(getattr(v, k))}" for k in v.get_fields_and_field_types()) + "}"
    if _is_sequence(v):
        return "[" + ", ".join(flow_text(x) for x in v) + "]"
    return scalar_text(v, truncate=None)


_FIXED_ARRAY = re.compile(r"^(.*)\[(\d+)\]$")


def flatten(msg, prefix: str = "") -> list[tuple[str, object]]:
    """(dotted field name, value) of every leaf; fixed-size arrays give one column per element
    (``name[i]``), variable-length sequences one cell in flow YAML."""
    out: list[tuple[str, object]] = []
    for name, ftype in msg.get_fields_and_field_types().items():
        v = getattr(msg, name)
        key = f"{prefix}{name}"
        if is_message(v):
            out += flatten(v, key + ".")
        elif _is_sequence(v):
            if _FIXED_ARRAY.match(ftype) and not ftype.startswith("sequence<"):
                for i, item in enumerate(v):
                    if is_message(item):
                        out += flatten(item, f"{key}[{i}].")
                    else:
                        out.append((f"{key}[{i}]", scalar_text(item, truncate=None)))
            else:
                out.append((key, flow_text(v)))
        else:
            out.append((key, v if isinstance(v, str) else scalar_text(v, truncate=None)))
    return out


def csv_line(values) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="").writerow(values)
    return buf.getvalue()


def rate_stats(stamps) -> dict | None:
    """Rate statistics of receive times [s] (ros2 topic hz): rate = 1 / mean interval."""
    t = list(stamps)
    if len(t) < 2:
        return None
    d = [b - a for a, b in zip(t, t[1:])]
    mean = sum(d) / len(d)
    return {
        "rate_hz": (1.0 / mean) if mean > 0 else math.inf,
        "min_s": min(d),
        "max_s": max(d),
        "std_s": statistics.pstdev(d),
        "window": len(t),
    }


def format_rate(s: dict) -> str:
    return (
        f"average rate: {s['rate_hz']:.3f}\n"
        f"\tmin: {s['min_s']:.3f}s max: {s['max_s']:.3f}s std dev: {s['std_s']:.5f}s window: {s['window']}"
    )


# ------------------------------------------------------------------ ROS side


class Session:
    """A fresh context, one hidden node, an EventsExecutor; SIGINT/SIGTERM set ``stop``."""

    def __init__(self, ros_args=None, name: str = "usvuav_topic"):
        import rclpy
        from rclpy.signals import SignalHandlerOptions

        from usvuav_msgs_py.runtime import make_executor, stop_on_signals

        self.rclpy = rclpy
        self.stop = threading.Event()
        self._old = {}
        if threading.current_thread() is threading.main_thread():
            self._old = stop_on_signals(self.stop)
        self.ctx = rclpy.context.Context()
        rclpy.init(args=ros_args, context=self.ctx, signal_handler_options=SignalHandlerOptions.NO)
        # a leading underscore hides the node, as the ros2 CLI does with its own
        self.node = rclpy.create_node(
            f"_{name}_{os.getpid()}", context=self.ctx, start_parameter_services=False, enable_rosout=False
        )
        self.executor = make_executor(self.ctx)
        self.executor.add_node(self.node)
        self.domain_id = self.ctx.get_domain_id()

    def spin(self, timeout_s: float) -> None:
        self.executor.spin_once(timeout_sec=timeout_s)

    def running(self) -> bool:
        return not self.stop.is_set() and self.ctx.ok()

    def wait_for_topic(self, topic: str, timeout_s: float) -> list[str] | None:
        """The types of ``topic`` once the graph knows it, None after ``timeout_s`` or a stop."""
        deadline = time.monotonic() + timeout_s
        while self.running():
            types = dict(self.node.get_topic_names_and_types()).get(topic)
            if types:
                return types
            if time.monotonic() >= deadline:
                return None
            self.spin(0.05)
        return None

    def settle(self, probe, quiet_s: float = 0.5, limit_s: float = 3.0) -> None:
        """Spin until ``probe()`` has not changed for ``quiet_s`` (at most ``limit_s``)."""
        end = time.monotonic() + limit_s
        last, since = probe(), time.monotonic()
        while self.running() and time.monotonic() < end and time.monotonic() - since < quiet_s:
            self.spin(0.05)
            now = probe()
            if now != last:
                last, since = now, time.monotonic()

    def close(self) -> None:
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.ctx)
        for s, h in self._old.items():
            signal.signal(s, h)


def absolute(topic: str) -> str:
    return topic if topic.startswith("/") else "/" + topic


def not_found(session: Session, topic: str, timeout_s: float) -> int:
    print(
        f"usvuav-topic: topic {topic} not seen on ROS_DOMAIN_ID={session.domain_id} within {timeout_s:g} s "
        f"(is the publisher running on this domain id? ROS_AUTOMATIC_DISCOVERY_RANGE="
        f"{os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE', 'SUBNET (default)')})",
        file=sys.stderr,
    )
    return 1


def _import_type(type_name: str):
    from usvuav_sim.bag.replay import msg_class

    try:
        return msg_class(type_name)
    except ImportError as e:
        print(f"usvuav-topic: cannot import message type {type_name}: {e}", file=sys.stderr)
        return None


def subscriber_qos(
    session: Session, topic: str, reliability: str = "auto", transient_local: bool = False, depth: int = 100
):
    """A QoS that matches the topic's publishers (see the module docstring)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    pubs = session.node.get_publishers_info_by_topic(topic)
    if reliability == "auto":
        rel = (
            ReliabilityPolicy.RELIABLE
            if all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE for p in pubs)
            else ReliabilityPolicy.BEST_EFFORT
        )
    else:
        rel = ReliabilityPolicy.RELIABLE if reliability == "reliable" else ReliabilityPolicy.BEST_EFFORT
    dur = (
        DurabilityPolicy.TRANSIENT_LOCAL
        if transient_local and pubs and all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in pubs)
        else DurabilityPolicy.VOLATILE
    )
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=rel, durability=dur)


def _wait_for_topic(session: Session, args):
    """(topic, its types, None) once ``args.topic`` is on the graph; (topic, None, exit code)
    when it did not show up within ``args.timeout`` (0 when the wait was interrupted)."""
    topic = absolute(args.topic)
    types = session.wait_for_topic(topic, args.timeout)
    if types is None:
        return topic, None, 0 if session.stop.is_set() else not_found(session, topic, args.timeout)
    return topic, types, None


def cmd_list(session: Session, args) -> int:
    def others():  # visible nodes: hidden ones (a leading underscore) are tools like this one
        names = session.node.get_fully_qualified_node_names()
        return sorted(n for n in names if not n.rsplit("/", 1)[-1].startswith("_"))

    deadline = time.monotonic() + args.timeout
    while session.running() and not others() and time.monotonic() < deadline:
        session.spin(0.05)
    if not others():
        print(
            f"usvuav-topic: no (visible) ROS node seen on ROS_DOMAIN_ID={session.domain_id} within {args.timeout:g} s",
            file=sys.stderr,
        )
    # let the rest of the graph arrive: until the topic list is quiet for 0.5 s
    session.settle(lambda: session.node.get_topic_names_and_types(), 0.5, max(0.5, deadline - time.monotonic()))
    for name, types in sorted(session.node.get_topic_names_and_types()):
        print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


def _wait_first_message(session: Session, received, topic: str, type_name: str, timeout: float | None) -> int | None:
    """Spin until ``received()`` counts a message: None once one came, else the exit code, 1 after
    ``timeout`` seconds (None: no bound) with a line naming the topic, 0 when stopped before."""
    deadline = time.monotonic() + timeout if timeout is not None else math.inf
    while session.running() and received() == 0:
        if time.monotonic() > deadline:
            print(
                f"usvuav-topic: no message on {topic} [{type_name}] within {timeout:g} s "
                f"(publishers: {session.node.count_publishers(topic)})",
                file=sys.stderr,
            )
            return 1
        session.spin(0.05)
    return None if received() else 0


def cmd_echo(session: Session, args) -> int:
    topic, types, code = _wait_for_topic(session, args)
    if types is None:
        return code
    cls = _import_type(types[0])
    if cls is None:
        return 2
    limit = 1 if args.once else args.count
    state = {"n": 0, "header_done": False}
    out = sys.stdout

    def cb(msg) -> None:
        try:
            _print(msg)
        except BrokenPipeError:  # `usvuav-topic echo ... | head`: the reader is gone
            _quiet_stdout()
            session.stop.set()

    def _print(msg) -> None:
        if limit and state["n"] >= limit:
            return
        state["n"] += 1
        if args.csv:
            cells = flatten(msg)
            if not state["header_done"] and not args.no_header:
                print(csv_line(k for k, _ in cells), file=out)
                state["header_done"] = True
            print(csv_line(v for _, v in cells), file=out, flush=True)
        else:
            print(message_to_yaml(msg, None if args.full_length else TRUNCATE) + "\n---", file=out, flush=True)

    qos = subscriber_qos(session, topic, args.qos_reliability, args.transient_local)
    session.node.create_subscription(cls, topic, cb, qos)
    # with -n or --once the first message is awaited for --timeout; without, echo runs until stopped
    code = _wait_first_message(session, lambda: state["n"], topic, types[0], args.timeout if limit else None)
    if code is not None:
        return code
    while session.running() and not (limit and state["n"] >= limit):
        session.spin(0.1)
    return 0


def cmd_hz(session: Session, args) -> int:
    topic, types, code = _wait_for_topic(session, args)
    if types is None:
        return code
    cls = _import_type(types[0])
    if cls is None:
        return 2
    stamps: deque = deque(maxlen=max(2, args.window))
    total = {"n": 0}

    def cb(_data: bytes) -> None:  # raw: the rate needs no deserialisation
        stamps.append(time.monotonic())
        total["n"] += 1

    session.node.create_subscription(cls, topic, cb, subscriber_qos(session, topic, args.qos_reliability), raw=True)
    # with --duration the window opens at the first message (matching a new subscription can take
    # seconds on a loaded host), awaited for --timeout; without, hz waits for messages until stopped
    code = _wait_first_message(session, lambda: total["n"], topic, types[0], args.timeout if args.duration else None)
    if code is not None:
        return code
    t0 = time.monotonic()
    end = t0 + args.duration if args.duration else math.inf
    next_print = t0 + 1.0
    last = None
    while session.running() and time.monotonic() < end:
        session.spin(0.05)
        if time.monotonic() >= next_print:
            next_print += 1.0
            s = rate_stats(stamps)
            if s is not None and total["n"] != last:
                last = total["n"]
                print(format_rate(s), flush=True)
    s = rate_stats(stamps)
    if s is None:
        print(f"usvuav-topic: fewer than 2 messages on {topic} in {time.monotonic() - t0:.1f} s", file=sys.stderr)
        return 1
    if total["n"] != last:
        print(format_rate(s), flush=True)
    return 0


def _endpoint_text(e) -> str:
    from rclpy.qos import HistoryPolicy

    q = e.qos_profile
    hist = q.history.name + (f" ({q.depth})" if q.history == HistoryPolicy.KEEP_LAST else "")
    return "\n".join(
        [
            f"Node name: {e.node_name}",
            f"Node namespace: {e.node_namespace}",
            f"Topic type: {e.topic_type}",
            f"Endpoint type: {e.endpoint_type.name}",
            "QoS profile:",
            f"  Reliability: {q.reliability.name}",
            f"  History (Depth): {hist}",
            f"  Durability: {q.durability.name}",
            f"  Liveliness: {q.liveliness.name}",
        ]
    )


def cmd_info(session: Session, args) -> int:
    topic, types, code = _wait_for_topic(session, args)
    if types is None:
        return code
    node = session.node
    # endpoints of other processes arrive one participant at a time: wait until the counts are
    # quiet for 0.5 s, and (a topic seen through a subscription only) up to 1 s more for a publisher
    counts = lambda: (node.count_publishers(topic), node.count_subscribers(topic))  # noqa: E731
    session.settle(counts, 0.5, 2.0)
    end = time.monotonic() + 1.0
    while session.running() and node.count_publishers(topic) == 0 and time.monotonic() < end:
        session.spin(0.05)
    if node.count_publishers(topic):
        session.settle(counts, 0.3, 1.0)
    pubs = node.get_publishers_info_by_topic(topic)
    subs = node.get_subscriptions_info_by_topic(topic)
    print(f"Type: {', '.join(types)}")
    if args.verbose:
        print(f"\nPublisher count: {len(pubs)}\n")
        for e in pubs:
            print(_endpoint_text(e) + "\n")
        print(f"Subscription count: {len(subs)}\n")
        for e in subs:
            print(_endpoint_text(e) + "\n")
    else:
        print(f"Publisher count: {len(pubs)}\nSubscription count: {len(subs)}")
    return 0


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="usvuav-topic", description="Inspect ROS 2 topics (the verbs of `ros2 topic`).")
    sub = ap.add_subparsers(dest="verb", required=True)

    def with_timeout(p):
        p.add_argument(
            "--timeout",
            type=float,
            default=DEFAULT_TIMEOUT_S,
            metavar="S",
            help=f"bound on the wait for the topic, and with echo -n/--once or hz --duration "
            f"for its first message [s] (default {DEFAULT_TIMEOUT_S:g})",
        )
        return p

    p = with_timeout(sub.add_parser("list", help="topics in the graph"))
    p.add_argument("-t", "--show-types", action="store_true", help="show each topic's type")

    p = with_timeout(sub.add_parser("echo", help="print the messages of a topic"))
    p.add_argument("topic")
    p.add_argument("--once", action="store_true", help="print one message and exit")
    p.add_argument("-n", "--count", type=int, default=0, metavar="N", help="exit after N messages")
    p.add_argument("--csv", action="store_true", help="one CSV line per message (header line first)")
    p.add_argument("--no-header", action="store_true", help="with --csv: no header line")
    p.add_argument("--full-length", action="store_true", help=f"do not cut strings/arrays at {TRUNCATE}")
    p.add_argument("--qos-reliability", choices=["auto", "reliable", "best_effort"], default="auto")
    p.add_argument(
        "--transient-local", action="store_true", help="also take the history transient-local publishers keep"
    )

    p = with_timeout(sub.add_parser("hz", help="receive rate of a topic"))
    p.add_argument("topic")
    p.add_argument("-w", "--window", type=int, default=10000, metavar="N", help="messages in the window")
    p.add_argument(
        "--duration",
        type=float,
        default=0.0,
        metavar="S",
        help="stop S seconds after the first message (default: run until stopped)",
    )
    p.add_argument("--qos-reliability", choices=["auto", "reliable", "best_effort"], default="auto")

    p = with_timeout(sub.add_parser("info", help="type, publishers and subscriptions of a topic"))
    p.add_argument("topic")
    p.add_argument("-v", "--verbose", action="store_true", help="every endpoint with its node and QoS")
    return ap.parse_args(argv)


def _quiet_stdout() -> None:
    """After a broken pipe: send what is left to /dev/null (no error at interpreter exit)."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())


VERBS = {"list": cmd_list, "echo": cmd_echo, "hz": cmd_hz, "info": cmd_info}


def run(argv=None) -> int:
    from rclpy.utilities import remove_ros_args

    full = list(sys.argv if argv is None else ["usvuav-topic", *argv])
    args = parse_args(remove_ros_args(full)[1:])
    session = Session(ros_args=full)
    try:
        return VERBS[args.verb](session, args)
    except KeyboardInterrupt:
        return 0
    except BrokenPipeError:  # `usvuav-topic list | head`
        _quiet_stdout()
        return 0
    finally:
        session.close()


def main(argv=None) -> None:
    sys.exit(run(argv))


if __name__ == "__main__":
    main()
