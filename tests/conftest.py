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
    scen.write_text(
        (ROOT / "config" / "scenarios" / "ship_short.yaml").read_text()
        + "plant:\n  ros__parameters:\n    max_steps: 150\n"
    )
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


# module fixtures that run a whole system: the tests that share one are kept on one xdist worker
# (scripts/test.sh runs --dist loadgroup), so the fixture runs once, not once per worker
SHARED_RUNS = ("mission_run", "short_runs", "walked", "built", "recorded_bag", "topic_tool_runs", "both_modes")


def pytest_collection_modifyitems(config, items):
    for item in items:
        for name in SHARED_RUNS:
            if name in getattr(item, "fixturenames", ()):
                item.add_marker(pytest.mark.xdist_group(f"{item.module.__name__}:{name}"))
                break


def worker_domains() -> range:
    """The ROS domain ids this pytest process may hand out: all of 1..200, or under pytest-xdist
    (scripts/test.sh runs the suite on several workers) a block of its own per worker, so two
    workers' tests never probe the same id at the same time."""
    n = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
    i = int(worker[2:]) if worker[2:].isdigit() else 0
    span = max(1, 200 // max(n, 1))
    return range(1 + i * span, 1 + (i + 1) * span)


def free_domain_id(offset: int = 0) -> int:
    """A domain id for this test: the next one in this worker's block (:func:`worker_domains`) from a
    start derived from the pid and ``offset``, that no usvuav process on this host holds (a campaign's
    workers, a run: ``system.claim_domain``)."""
    from usvuav_sim.run.system import domain_free

    ids = worker_domains()
    d0 = (os.getpid() * 7 + offset) % len(ids)
    order = [ids[(d0 + i) % len(ids)] for i in range(len(ids))]
    return next((d for d in order if domain_free(d)), order[0])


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
