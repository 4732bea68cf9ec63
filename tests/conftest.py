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


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now (the OS's pick)."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def write_tiny_campaign(tmp_path: Path, grid_key: str = "quantizer_channel.tau_r.rho") -> Path:
    """A 4-run campaign (the proposed scheme, ``grid_key`` at 0.6 and 0.9, seeds 1 and 2) on
    ship_short cut to 150 steps, written into ``tmp_path``; returns the campaign file."""
    scen = tmp_path / "tiny_scenario.yaml"
    scen.write_text((ROOT / "config" / "scenarios" / "ship_short.yaml").read_text()
                    + "plant:\n  ros__parameters:\n    max_steps: 150\n")
    camp = tmp_path / "tiny.yaml"
    camp.write_text(f"""
name: tiny
base: {scen.name}
schemes: [proposed]
grid:
  "{grid_key}": [0.6, 0.9]
seeds: [1, 2]
wall_limit_s: 60
""")
    return camp


def free_domain_id(offset: int = 0) -> int:
    """A domain id for this test run: derived from the pid so concurrent runs differ, and the next
    one no usvuav process on this host holds (a campaign's workers, a run: ``system.claim_domain``)."""
    from usvuav_sim.run.system import domain_free

    d0 = (os.getpid() * 7 + offset) % 200
    return next((1 + (d0 + i) % 200 for i in range(200) if domain_free(1 + (d0 + i) % 200)), 1 + d0)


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
