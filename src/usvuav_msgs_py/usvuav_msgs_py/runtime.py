"""Process entry points for the nodes: rclpy init, an EventsExecutor spin_once loop, clean shutdown.

EventsExecutor.spin() is broken in rclpy 7.1 (busy loop, ignores signals) but its
spin_once in a `while rclpy.ok()` loop works and is the fastest executor here.
"""
from __future__ import annotations

import sys

import rclpy
from rclpy.executors import ExternalShutdownException

from .params import ConfigError


def make_executor(context=None):
    try:
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    except ImportError:  # pragma: no cover - older rclpy
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor(context=context)


def run_node(node_cls, args=None) -> int:
    """Start ``node_cls()`` in its own process; returns the exit code."""
    rclpy.init(args=args)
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
        while rclpy.ok() and not getattr(node, "done", False):
            executor.spin_once(timeout_sec=getattr(node, "spin_timeout_s", 0.1))
            tick = getattr(node, "tick", None)
            if tick is not None:
                tick()
        code = getattr(node, "exit_code", 0)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def main_for(node_cls):
    """A console_scripts main() for ``node_cls``."""
    def main(args=None):
        sys.exit(run_node(node_cls, args if args is not None else sys.argv))
    return main
