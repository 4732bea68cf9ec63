"""The vehicles' actuator interfaces (usvuav_sim.plant.command_policy): a command value older than
its age is replaced by the vehicle's safe command, a fresh one is applied at once; the drone's
levelling law levels a tilted drone; and through the plant, a ship in a link outage no longer
holds its last yaw moment."""

import json
import math
import os
import subprocess

import numpy as np
import pytest
from conftest import ROOT, free_domain_id
from hypothesis import given, settings
from hypothesis import strategies as st

from usvuav_sim.plant.command_policy import (
    AircraftCommandPolicy,
    AircraftPolicyParams,
    ShipCommandPolicy,
    ShipPolicyParams,
)
from usvuav_sim.plant.quadrotor_model import Quadrotor, QuadrotorParams

DT = 0.1


@settings(max_examples=200, deadline=None, derandomize=True)
@given(tau_u=st.floats(-2e6, 2e6), tau_r=st.floats(-3e6, 3e6), age_u=st.floats(0.0, 1.0), age_r=st.floats(0.0, 1.0))
def test_a_fresh_command_is_applied_as_it_is(tau_u, tau_r, age_u, age_r):
    pol = ShipCommandPolicy(ShipPolicyParams(max_age_s=1.0, thrust_ramp_s=10.0), DT)
    assert pol.apply(tau_u, tau_r, age_u, age_r) == (tau_u, tau_r)
    assert pol.stats()["engaged"] == 0


def test_an_old_ship_command_goes_to_rudder_amidships_and_a_thrust_ramp():
    pol = ShipCommandPolicy(ShipPolicyParams(max_age_s=1.0, thrust_ramp_s=10.0), DT)
    assert pol.apply(8e5, -4e5, 0.0, 0.0) == (8e5, -4e5)
    held = [pol.apply(8e5, -4e5, 0.1 * (k + 1), 0.1 * (k + 1)) for k in range(130)]  # an outage: ages grow
    ages = [0.1 * (k + 1) for k in range(130)]
    for (u, r), age in zip(held, ages):
        if age <= 1.0 + 1e-9:
            assert (u, r) == (8e5, -4e5)  # within its age: held, as the actuator holds it
        else:
            assert r == 0.0  # the yaw moment at once to zero
            assert u == pytest.approx(8e5 * max(0.0, 1.0 - (age - 1.0) / 10.0))  # the thrust's ramp
    assert held[-1][0] == 0.0
    assert pol.apply(5e5, 1e5, 0.2, 0.2) == (5e5, 1e5)  # a fresh one applied at once
    s = pol.stats()
    assert s["engaged"] == 1 and s["safe_steps"] == 120 and s["longest_s"] == pytest.approx(12.0)
    pol.apply(5e5, 1e5, 0.1, 3.0)  # one channel old is an engagement too
    assert pol.stats()["engaged"] == 2
    # a newer packet that is still too old does not restart the ramp: it goes on from where it was
    ramp = [pol.apply(9e5, 0.0, age, 0.0)[0] for age in (1.1, 1.2, 1.3, 1.15, 1.25)]
    assert ramp == pytest.approx([5e5 * (1 - k * 0.1 / 10.0) for k in range(1, 6)])


def _drone():
    return QuadrotorParams()


@pytest.mark.parametrize(
    "phi_deg, theta_deg, rates",
    [(30.0, -20.0, (1.0, -1.0, 2.0)), (-45.0, 40.0, (0.0, 0.0, 0.0)), (10.0, 0.0, (-1.5, 1.5, -1.0))],
)
def test_the_levelling_law_levels_a_tilted_drone(phi_deg, theta_deg, rates):
    """From a tilt with rates (within what the moment limits can stop before 90 deg: d tau_max /
    I_xx = 1.96 rad/s^2 stops 1.5 rad/s in 0.6 rad), in closed loop on the plant's model at the control period: level
    within 0.5 deg after 5 s (the loop s^2 + 2 zeta w s + w^2 at w = 4, zeta = 0.9 settles in about
    4 / (zeta w) = 1.1 s); the yaw rate down by at least what the yaw moment's limit allows
    (tau_psi_max / I_zz = 0.168 rad/s^2 for 5 s, to within 0.02 rad/s: the rotors' drag torque is
    a weak yaw actuator); the climb rate near zero, the altitude lost under 2 m, every output within
    the drone's limits."""
    p = AircraftPolicyParams()
    v = _drone()
    x0 = [0.0, 0.0, 50.0, math.radians(phi_deg), math.radians(theta_deg), 0.3, 1.0, -1.0, 0.5, *rates]
    quad = Quadrotor(v, x0, 0.02)
    pol = AircraftCommandPolicy(p, v, DT)
    z_min = 50.0
    for _ in range(50):
        # (1 s: older than max_age_s, younger than hold.after_s: the levelling law, not yet the hold)
        F, t_phi, t_theta, t_psi = pol.apply((0.0, 0.0, 0.0, 0.0), (1.0, 1.0, 1.0, 1.0), quad.x)
        assert 0.0 <= F <= p.F_max and abs(t_phi) <= p.tau_rp_max and abs(t_theta) <= p.tau_rp_max
        assert abs(t_psi) <= p.tau_psi_max
        quad.step(F, t_phi, t_theta, t_psi, DT)
        z_min = min(z_min, quad.x[2])
    x = quad.x
    tilt = math.degrees(math.acos(math.cos(x[3]) * math.cos(x[4])))
    r_bound = max(0.0, abs(rates[2]) - 5.0 * p.tau_psi_max / v.I_zz) + 0.02
    assert tilt < 0.5 and abs(x[11]) < r_bound and abs(x[8]) < 0.2, x
    assert z_min > 48.0, z_min
    assert pol.stats()["engaged"] == 1 and pol.stats()["safe_steps"] == 50


def test_a_fresh_drone_command_is_applied_and_one_old_channel_levels_it():
    pol = AircraftCommandPolicy(AircraftPolicyParams(max_age_s=0.5), _drone(), DT)
    x = np.zeros(12)
    x[3] = 0.2
    cmd = (20.0, 1.0, -1.0, 0.1)
    assert pol.apply(cmd, (0.0, 0.5, 0.2, 0.0), x) == cmd
    out = pol.apply(cmd, (0.0, 0.6, 0.2, 0.0), x)
    assert out == pol.level(x) and out[1] < 0.0  # rolled right: a moment to the left


def _run(tmp_path, name, extra: str, seed: int = 3) -> dict:
    scen = tmp_path / f"{name}.yaml"
    scen.write_text((ROOT / "config" / "scenarios" / "ship_short.yaml").read_text() + extra)
    env = dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(80)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    p = subprocess.run(
        [
            str(ROOT / "scripts" / "run.sh"),
            "--scenario",
            str(scen),
            "--out",
            str(tmp_path / name),
            "--single-process",
            "--quiet",
            "--no-report",
            "--seed",
            str(seed),
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads((tmp_path / name / "metrics.json").read_text())


OUTAGE = """quantizer_channel:
  ros__parameters:
    usv:
      faults: {outage_start_s: [30.0], outage_end_s: [45.0]}
"""


@pytest.mark.slow
def test_through_an_outage_the_ship_applies_its_safe_command(tmp_path):
    """ship_short with a 15 s outage of the ship's link at 30 s: the actuator interface engages once,
    for the outage less its age (14 s, within a step), and the ship, on zero yaw moment, turns less
    than with its last moment held for the whole outage (the ablation: max_age_s beyond the run),
    where the held moment drives it off its path."""
    safe = _run(tmp_path, "safe", OUTAGE)
    held = _run(
        tmp_path,
        "held",
        OUTAGE
        + """plant:
  ros__parameters:
    command_policy:
      usv: {max_age_s: 1.0e+6}
""",
    )
    s = safe["safe_command"]["usv"]
    assert s["engaged"] == 1 and abs(s["longest_s"] - 14.0) <= DT + 1e-9, s
    assert held["safe_command"]["usv"]["engaged"] == 0
    assert safe["usv"]["link"]["tau_r"]["held_steps"] >= 150
    assert safe["usv"]["mae_z_se_m"] < held["usv"]["mae_z_se_m"], (safe["usv"], held["usv"])
