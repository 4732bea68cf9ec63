"""Delay margins (usvuav_control.laws.delay_margin) and the predictor of the link's known delay
(usvuav_control.laws.predictor): the computed margins against closed-loop runs of the real laws at that
delay, and the predictor's hover behind a delayed link."""

import math
from collections import namedtuple

import numpy as np
import pytest

from usvuav_control.factories import aircraft_controller
from usvuav_control.laws.delay_margin import continuous_margin, drone_loops, loop_margins, margin_steps, ship_loops
from usvuav_control.laws.predictor import AircraftDelayPredictor, AircraftModel
from usvuav_msgs_py.params import load_config, prefixed
from usvuav_sim.plant.quadrotor_model import Quadrotor, QuadrotorParams

DT = 0.1
Ref = namedtuple("Ref", "x y z vx vy vz psi r")


def test_the_margins_of_a_known_loop():
    """s^2 + 2 s + 1 (w_n 1, zeta 1): w_c solves w^4 = 4 w^2 + 1 (2.058), PM = atan(2 w_c) = 76.3
    deg, delay margin 0.647 s; sampled at 0.1 s it stands 5 steps (0.647 / 0.1 less the hold's half
    step) and not 6. A first-order loop of rate a: PM 90 deg, pi / (2 a)."""
    m = continuous_margin(2.0, 1.0)
    assert m["omega_c"] == pytest.approx(2.058, abs=1e-3) and m["phase_margin_deg"] == pytest.approx(76.35, abs=0.01)
    assert m["delay_margin_s"] == pytest.approx(0.647, abs=1e-3)
    assert margin_steps(2.0, 1.0, DT) == 5
    f = loop_margins(1.0, 0.0, DT)
    assert f["delay_margin_s"] == pytest.approx(math.pi / 2) and 13 <= f["steps"] <= 15


def test_the_defaults_margins():
    """At the defaults the drone's roll / pitch loops stand 1 step of delay (both laws), z 2; the
    ship's heading 13 (docs/equations.md, "Delay margins")."""
    cfg = load_config()
    c, u, p = cfg["uav_controller"], cfg["usv_controller"], cfg["plant"]
    fuzzy, pid = drone_loops("adaptive_fuzzy_dsc", c), drone_loops("cascaded_pid", c)
    assert fuzzy["roll / pitch"] == pytest.approx((6.25, 10.0)) and fuzzy["x / y"] == pytest.approx((0.525, 0.225))
    assert [loop_margins(*fuzzy[k], DT)["steps"] for k in ("roll / pitch", "yaw", "z", "x / y")] == [1, 1, 2, 14]
    assert [loop_margins(*pid[k], DT)["steps"] for k in ("roll / pitch", "yaw", "z", "x / y")] == [1, 2, 2, 14]
    ship = ship_loops("adaptive_fuzzy_dsc", u, p["usv.m_r"], p["usv.d_r1"])
    assert loop_margins(*ship["heading"], DT)["steps"] == 13


def _hover(law: str, delay: int, predict: int, t_end: float = 30.0) -> float:
    """The law holding a hover from 5 deg of roll and 3 of pitch, its commands delayed ``delay``
    steps, the predictor carrying ``predict``; the largest tilt of the last 10 s [deg]."""
    cfg = load_config(overrides={"uav_controller": {"law": law}})
    c = aircraft_controller(cfg["uav_controller"])
    qp = QuadrotorParams.from_config(prefixed(cfg["plant"], "uav."))
    quad = Quadrotor(qp, [0, 0, 20, math.radians(5), math.radians(-3), 0.2, 0, 0, 0, 0, 0, 0], 0.02)
    u_c = cfg["uav_controller"]
    pred = AircraftDelayPredictor(
        AircraftModel(u_c["m"], u_c["g"], u_c["predictor.I_rp_over_d"], u_c["predictor.I_zz"]), predict, DT
    )
    ref = Ref(0.0, 0.0, 20.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    line = [(0.0, 0.0, 0.0, 0.0)] * delay  # (as the link: zero until the first packet arrives)
    tilts = []
    for _ in range(int(t_end / DT)):
        xs, rs = pred.predict(quad.x, ref)
        u = c.compute(np.array(xs), rs, 0.0, DT)
        pred.sent(u)
        line.append(u)
        quad.step(*line.pop(0), DT)
        tilts.append(math.degrees(math.acos(min(1.0, math.cos(quad.x[3]) * math.cos(quad.x[4])))))
    return max(tilts[-100:])


@pytest.mark.parametrize("law", ["adaptive_fuzzy_dsc", "cascaded_pid"])
def test_the_roll_margin_of_one_step_holds_in_closed_loop(law):
    """Each law behind 1 step of delay keeps its hover (the paper's law in a small cycle, < 3 deg);
    behind 2 it does not (> 5 deg, growing to the moment limits): the computed margin, 1 step."""
    assert _hover(law, 1, 0) < 3.0
    assert _hover(law, 2, 0) > 5.0


@pytest.mark.parametrize("law", ["adaptive_fuzzy_dsc", "cascaded_pid"])
@pytest.mark.parametrize("delay", [2, 4])
def test_the_predictor_of_the_known_delay_restores_the_hover(law, delay):
    """Behind 2 and 4 steps of delay, each law with the predictor carrying that delay holds the
    hover level (< 0.5 deg), where without it the drone leaves the hover."""
    assert _hover(law, delay, delay) < 0.5
    assert _hover(law, delay, 0) > 5.0


def test_the_prediction_is_the_nominal_drone_ahead():
    """On a drone without drag the prediction over 3 steps of known commands matches the plant's own
    integration to within the Euler sub-steps' error (1 cm, 0.1 deg)."""
    qp = QuadrotorParams(k_dx=0.0, k_dy=0.0, k_dz=0.0, k_ax=0.0, k_ay=0.0, k_az=0.0)
    pred = AircraftDelayPredictor(AircraftModel(qp.m, qp.g, qp.I_xx / qp.d, qp.I_zz), 3, DT)
    x0 = [1.0, 2.0, 20.0, 0.05, -0.03, 0.3, 1.0, 0.5, 0.2, 0.1, -0.1, 0.05]
    cmds = [(20.5, 0.3, -0.2, 0.05), (19.8, -0.1, 0.1, 0.0), (19.6, 0.0, 0.2, -0.05)]
    for u in cmds:
        pred.sent(u)
    ref = Ref(0.0, 0.0, 20.0, 1.0, 0.0, 0.5, 0.0, 0.1)
    xs, rs = pred.predict(x0, ref)
    quad = Quadrotor(qp, x0, 0.02)
    for u in cmds:
        quad.step(*u, DT)
    assert np.allclose(xs[:3], quad.x[:3], atol=0.01) and np.allclose(xs[3:6], quad.x[3:6], atol=math.radians(0.1))
    assert (rs.x, rs.z, rs.psi) == pytest.approx((0.3, 20.15, 0.03))
    none = AircraftDelayPredictor(AircraftModel(qp.m, qp.g, 1.0, 1.0), 0, DT)
    assert none.predict(x0, ref) == (x0, ref)


def test_the_known_delay_and_the_ages_are_set_from_the_link():
    """plant.command_ages and uav_controller.predictor.delay_steps are set at load from the link's
    faults (a value in a file is replaced): none without faults; the bad link's 2 steps with them,
    and none when the predictor is off."""
    nominal = load_config("mission")
    assert not nominal["plant"]["command_ages"] and nominal["uav_controller"]["predictor.delay_steps"] == 0
    bad = load_config("mission_bad_link", {"uav_controller": {"predictor.delay_steps": 7}})
    assert bad["plant"]["command_ages"] and bad["uav_controller"]["predictor.delay_steps"] == 2
    off = load_config("mission_bad_link", {"uav_controller": {"predictor.enabled": False}})
    assert off["uav_controller"]["predictor.delay_steps"] == 0
