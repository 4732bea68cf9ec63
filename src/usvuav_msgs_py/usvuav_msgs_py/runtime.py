"""Process entry points for the nodes: rclpy init, an EventsExecutor spin_once loop, clean shutdown.

EventsExecutor.spin() is broken in rclpy 7.1 (busy loop, ignores signals) but its
spin_once in a `while rclpy.ok()` loop works and is the fastest executor here.
"""

from __future__ import annotations

import signal
import sys
import threading
import time

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.signals import SignalHandlerOptions

from .params import ConfigError


def make_executor(context=None):
    try:
        from rclpy.experimental import EventsExecutor

        return EventsExecutor(context=context)
    except ImportError:  # pragma: no cover - older rclpy
        from rclpy.executors import SingleThreadedExecutor

        return SingleThreadedExecutor(context=context)


def stop_on_signals(event: threading.Event) -> dict:
    """Make SIGINT and SIGTERM set ``event``; returns the handlers they replace (to restore).

    The handler does not call ``event.set()`` itself. A Python signal handler runs on the main
    thread between two bytecodes, possibly while that thread holds the event's lock (inside
    ``event.wait(t)``, which a paced loop calls for every message, or inside ``event.set()``), and
    that lock is not reentrant: the process would hang for good (`test_ros_tools.py`
    `test_a_stop_signal_never_deadlocks_on_the_event`). The handler starts a thread that sets the
    event as soon as the main thread lets the lock go.
    """

    def handler(signum, frame):
        # daemon: a non-daemon thread registers with threading's shutdown lock, which the main thread
        # may hold when the signal lands (joining threads at exit), and would hang the same way
        threading.Thread(target=event.set, name="stop-on-signal", daemon=True).start()

    return {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}


def stop_signal(previous, received):
    """The signal a node stops by, after ``received`` came on top of ``previous`` (None at first): a
    SIGINT is kept, so Ctrl-C's acknowledgement budget is not cut by a SIGTERM after it."""
    return previous if previous == signal.SIGINT else received


def run_node(node_cls, args=None, ack_timeout_s: float = 0.5, drain_timeout_s: float = 30.0) -> int:
    """Start ``node_cls()`` in its own process; returns the exit code.

    SIGINT and SIGTERM end the spin loop through a flag (not by shutting the context
    down at once), so that before the node goes away every reliable publisher waits
    until its readers, the recorder among them, acknowledged what was sent: a run
    stopped while the recorder lags behind still has every message in its bag. The
    wait ends as soon as everything is acknowledged; it is bounded by
    ``drain_timeout_s`` at the end of a run (SIGINT, or the node is done: a recorder
    starved by a loaded machine may need seconds to catch up) and by ``ack_timeout_s``
    on SIGTERM (stop now: the run is aborted, e.g. a node died, and a dead reader
    stays matched until its lease runs out, so that wait always runs to its bound).

    ``ack_timeout_s`` is short because the SIGTERM has often waited already: a publish to a
    reader SIGKILLed while it held its Fast DDS shared-memory port's lock blocks for 1 s (the
    transport's timed lock), and a node publishing a step's pose and twist to it blocks twice
    before it sees the signal (measured: up to 2.0 s). A live recorder acknowledges within
    milliseconds; 0.5 s keeps a killed node's run within the 5 s teardown asked of it.

    A SIGINT, once seen, is kept: the launcher of a run in which a node was respawned stops the
    nodes with SIGTERM, and on Ctrl-C that SIGTERM follows the terminal's SIGINT within a moment.

    A node with a ``drain(executor)`` method (a sink: the recorder, the Foxglove bridge) does not
    wait for acknowledgements: once asked to stop it takes what is still queued for it instead.
    """
    stop = {"requested": False, "signal": None}

    def request_stop(signum, frame):
        stop["requested"] = True
        stop["signal"] = stop_signal(stop["signal"], signum)

    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    old = {sig: signal.signal(sig, request_stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    node = None
    code = 0
    try:
        try:
            node = node_cls()
        except ConfigError as e:
            print(f"[ERROR] {node_cls.__name__}: {e}", file=sys.stderr, flush=True)
            return 2
        executor = make_executor()
        executor.add_node(node)
        while rclpy.ok() and not stop["requested"] and not getattr(node, "done", False):
            executor.spin_once(timeout_sec=getattr(node, "spin_timeout_s", 0.1))
            tick = getattr(node, "tick", None)
            if tick is not None:
                tick()
        code = getattr(node, "exit_code", 0)
        drain = getattr(node, "drain", None)
        if drain is not None:
            drain(executor)
        elif rclpy.ok():
            # one budget for all publishers: a reader that died unannounced (SIGKILL) is
            # still matched until its lease runs out and would otherwise hold each wait
            deadline = time.monotonic() + (ack_timeout_s if stop["signal"] == signal.SIGTERM else drain_timeout_s)
            for pub in node.publishers:
                left = deadline - time.monotonic()
                if left <= 0 or not pub.wait_for_all_acked(Duration(seconds=left)):
                    break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
        for sig, h in old.items():
            signal.signal(sig, h)
    return code


def main_for(node_cls):
    """A console_scripts main() for ``node_cls``."""

    def main(args=None):
        sys.exit(run_node(node_cls, args if args is not None else sys.argv))

    return main
