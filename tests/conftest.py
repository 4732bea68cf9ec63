"""Test isolation: every DDS participant of a test run stays in its own domain.

In-process tests use one rclpy Context per test with discovery OFF (nodes in one
context still talk, separate contexts and other processes do not). Tests that
start processes give them a ROS_DOMAIN_ID of their own (see `free_domain_id`).
"""
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def free_domain_id(offset: int = 0) -> int:
    """A domain id for this test run: derived from the pid so concurrent runs differ."""
    return 1 + (os.getpid() * 7 + offset) % 200


@pytest.fixture
def ros_context():
    import rclpy
    from rclpy.context import Context

    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "OFF"
    ctx = Context()
    rclpy.init(context=ctx, domain_id=free_domain_id(17), signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    yield ctx
    rclpy.try_shutdown(context=ctx)


def overrides(params: dict):
    """rclpy Parameter list from a flat dict."""
    from rclpy.parameter import Parameter

    return [Parameter(k, value=v) for k, v in params.items()]


@pytest.fixture
def venv_python() -> str:
    return sys.executable
