"""The LVS on any polyline (issue: guidance for any path): a property test over random paths.

Turn angles from 0 to 175 deg, legs from 10 m to 1 km, up to 10 legs; hypothesis draws them
deterministically (derandomize), so the same 200 paths run every time.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from usvuav_guidance.lvs import PROGRESS_RATE, LogicVirtualShip, LvsStart, WaypointPath
from usvuav_guidance.watchdog import StallLimits, StallWatchdog
from usvuav_msgs_py.params import load_config

DT, U_D, LOOKAHEAD = 0.1, 4.0, 100.0
G = load_config()["guidance"]  # the shipped clean start: ahead, ramps, yaw-acceleration bound
CLEAN_START = LvsStart(G["usv.start_ahead_m"], G["usv.accel_mps2"], G["usv.yaw_accel_max_rad_s2"], G["usv.decel_mps2"])
STALL = StallLimits.from_config(load_config()["plant"])


@st.composite
def polylines(draw):
    n = draw(st.integers(1, 10))  # legs
    log_len = st.floats(math.log(10.0), math.log(1000.0))
    lengths = [math.exp(draw(log_len)) for _ in range(n)]
    turns = [draw(st.floats(0.0, 175.0)) * draw(st.sampled_from((-1.0, 1.0))) for _ in range(n - 1)]
    psi = draw(st.floats(-math.pi, math.pi))
    pts = [(0.0, 0.0)]
    for i, length in enumerate(lengths):
        if i:
            psi += math.radians(turns[i - 1])
        pts.append((pts[-1][0] + length * math.cos(psi), pts[-1][1] + length * math.sin(psi)))
    return [p[0] for p in pts], [p[1] for p in pts]


@pytest.mark.slow
@settings(
    max_examples=200, derandomize=True, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(polylines())
def test_lvs_reaches_the_end_of_any_polyline(path_xy):
    path = WaypointPath(*path_xy)
    lvs = LogicVirtualShip(path, U_D, LOOKAHEAD)
    t_max = 1.5 * path.total_length / U_D + 60.0
    r_bound = 2.0 * U_D / LOOKAHEAD  # eq (11) with L1 >= l: |a| <= 2 u^2 / l
    prev, s_prev, sigma_prev, k = lvs.state(), lvs.s, lvs.sigma, 0
    while not lvs.finished and k * DT <= t_max:
        st_ = lvs.step(DT)
        k += 1
        assert math.hypot(st_.x - prev.x, st_.y - prev.y) <= U_D * DT * 1.01
        assert abs(st_.r) <= r_bound * (1 + 1e-12)
        assert lvs.s >= s_prev and lvs.sigma >= sigma_prev  # progress and reference point never go back
        assert lvs.sigma - sigma_prev <= PROGRESS_RATE * U_D * DT + 1e-9  # the reference point does not jump
        prev, s_prev, sigma_prev = st_, lvs.s, lvs.sigma
    assert lvs.finished and k * DT <= t_max, f"not at the end after {k * DT:.0f} s (bound {t_max:.0f} s)"
    assert lvs.progress == 1.0
    # where it stops: W_n abeam. The LVS turns with a radius >= l / 2, so after a sharp turn it
    # overshoots the last leg by up to ~1.5 l (1.48 l measured over 1000 more paths), and the L1
    # cross-track mode decays as exp(-x / l): a last leg of 3 l leaves e^-3 of it (7.5 m measured)
    end = np.array(path.points[-1])
    off = float(np.hypot(*(np.array([prev.x, prev.y]) - end)))
    bound = 0.1 * LOOKAHEAD if path.lengths[-1] >= 3.0 * LOOKAHEAD else 1.6 * LOOKAHEAD
    assert off <= bound, f"{off:.1f} m from W_n (last leg {path.lengths[-1]:.0f} m)"


@pytest.mark.slow
@settings(
    max_examples=200, derandomize=True, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(polylines(), st.floats(-0.3, 0.3))
def test_the_shipped_clean_start_finishes_any_polyline_without_a_stall(path_xy, heading_error):
    # the LVS as the runs build it (from the ship at rest 6 m behind W_1, off the first leg's heading
    # by up to 17 deg), with the stall watchdog of the plant: it must never fire on the LVS alone
    path = WaypointPath(*path_xy)
    psi = path.leg_heading(0) + heading_error
    x0, y0 = path.points[0]
    ship = (x0 - 6.0 * math.cos(psi), y0 - 6.0 * math.sin(psi), psi, 0.0, 0.0, 0.0)
    lvs = LogicVirtualShip(path, U_D, LOOKAHEAD, 5, CLEAN_START, ship)
    dog = StallWatchdog(STALL)
    ramps = U_D / CLEAN_START.accel_mps2 + U_D / CLEAN_START.decel_mps2
    t_max = 1.5 * path.total_length / U_D + 60.0 + ramps
    k = 0
    while not lvs.finished and k * DT <= t_max:
        why = dog.update(k * DT, lvs.s, lvs.off_path, lvs.eta, (lvs.x, lvs.y), (lvs.x, lvs.y), path.total_length)
        assert why is None, why
        st_ = lvs.step(DT)
        k += 1
        assert abs(st_.r) <= 2.0 * U_D / LOOKAHEAD * (1 + 1e-12)
    assert lvs.finished and k * DT <= t_max, f"not at the end after {k * DT:.0f} s (bound {t_max:.0f} s)"


def test_a_closed_path_starts_at_its_start():
    # W_n = W_1: the LVS placed near W_1 begins the path, it does not take itself for finished
    square = WaypointPath([0.0, 400.0, 400.0, 0.0, 0.0], [0.0, 0.0, 400.0, 400.0, 0.0])
    lvs = LogicVirtualShip(square, U_D, LOOKAHEAD, 5, CLEAN_START, (-10.0, -4.0, 0.0, 0.0, 0.0, 0.0))
    assert lvs.s < 10.0
    while not lvs.finished:
        lvs.step(DT)
    assert lvs.distance > 0.9 * square.total_length


def test_a_lawnmower_is_followed_turn_by_turn():
    # 180 deg turns made of two 90 deg corners 120 m apart (a leg a little longer than l):
    # the LVS visits every sweep, in order, and its r_sl never steps
    xs, ys = [0.0], [0.0]
    for i in range(4):
        x_end = 600.0 if i % 2 == 0 else 0.0
        xs += [x_end, x_end]
        ys += [ys[-1], ys[-1] + 120.0]
    path = WaypointPath(xs[:-1], ys[:-1])
    lvs = LogicVirtualShip(path, U_D, LOOKAHEAD)
    rs, visited = [0.0], set()
    while not lvs.finished:
        st_ = lvs.step(DT)
        rs.append(st_.r)
        for sweep in range(4):
            if abs(st_.y - 120.0 * sweep) < 5.0 and 250.0 < st_.x < 350.0:
                visited.add(sweep)
    assert visited == {0, 1, 2, 3}
    assert np.max(np.abs(np.diff(rs[:-1]))) < 0.05 * np.max(np.abs(rs))
