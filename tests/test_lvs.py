"""Tests of the logic virtual ship (Section 3.1, eq 11-13) and the eq (59) profile reference."""

import math

import numpy as np
import pytest

from usvuav_guidance.lvs import (
    PROGRESS_RATE,
    LogicVirtualShip,
    LvsState,
    ProfileVirtualShip,
    WaypointPath,
    YawRateProfile,
    desired_heading,
    l1_lateral_acceleration,
    wrap_angle,
)

DT, SPEED, LOOKAHEAD = 0.1, 4.0, 100.0
EQ59 = YawRateProfile(t_end=(30.0, 70.0, 170.0), r0=(0.005, 0.0, -0.05), tau=(300.0, 0.0, 0.0))


def run_to_end(lvs, max_steps=100_000):
    """The states of each step and the reference point's arc length sigma with each."""
    states, sigmas = [lvs.state()], [lvs.sigma]
    while not lvs.finished and len(states) < max_steps:
        states.append(lvs.step(DT))
        sigmas.append(lvs.sigma)
    return states, sigmas


def circumradius(a, b, c):
    """Signed radius of the circle through three points (positive = counter-clockwise)."""
    ab, bc, ca = np.linalg.norm(b - a), np.linalg.norm(c - b), np.linalg.norm(a - c)
    cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return ab * bc * ca / (2.0 * cross)


# --- WaypointPath geometry -------------------------------------------------------


def test_path_lengths_and_point_at():
    p = WaypointPath([0.0, 3.0, 3.0], [0.0, 4.0, 10.0])
    np.testing.assert_allclose(p.lengths, [5.0, 6.0], rtol=1e-15)
    assert p.total_length == 11.0 and p.n_segments == 2
    np.testing.assert_allclose(p.cumulative, [0.0, 5.0, 11.0])
    np.testing.assert_allclose(p.point_at(2.5), [1.5, 2.0], atol=1e-15)
    np.testing.assert_allclose(p.point_at(5.0), [3.0, 4.0], atol=1e-15)
    np.testing.assert_allclose(p.point_at(8.0), [3.0, 7.0], atol=1e-15)
    np.testing.assert_allclose(p.point_at(-3.0), [0.0, 0.0])  # clamped to the ends
    np.testing.assert_allclose(p.point_at(99.0), [3.0, 10.0])
    assert p.leg_heading(0) == pytest.approx(math.atan2(4.0, 3.0), abs=1e-15)
    assert p.leg_heading(1) == pytest.approx(math.pi / 2, abs=1e-15)


def test_nearest_in_window():
    p = WaypointPath([0.0, 3.0, 3.0], [0.0, 4.0, 10.0])
    assert p.nearest_in_window((3.0, 0.0), 0.0, 11.0) == pytest.approx(1.8, abs=1e-14)  # 3 * 0.6
    assert p.nearest_in_window((3.0, 6.0), 0.0, 11.0) == pytest.approx(7.0, abs=1e-14)  # on the second leg
    assert p.nearest_in_window((3.0, 6.0), 0.0, 4.0) == pytest.approx(4.0, abs=1e-14)  # the window's end
    assert p.nearest_in_window((3.0, 13.0), 6.0, 20.0) == pytest.approx(14.0, abs=1e-14)  # beyond W_n
    assert p.nearest_in_window((-3.0, -4.0), -10.0, 5.0) == pytest.approx(-5.0, abs=1e-14)  # before W_1
    assert p.nearest_in_window((0.5, 5.0), 6.0, 11.0) == pytest.approx(6.0, abs=1e-14)  # never before s_lo
    # a path that folds back: the nearest point overall is a later sweep, the window keeps it local
    fold = WaypointPath([0.0, 100.0, 100.0, 0.0], [0.0, 0.0, 20.0, 20.0])
    assert fold.nearest_in_window((50.0, 12.0), 0.0, 100.0) == pytest.approx(50.0, abs=1e-12)
    assert fold.nearest_in_window((50.0, 12.0), 0.0, 300.0) == pytest.approx(170.0, abs=1e-12)


def test_circle_exit_is_the_forward_intersection():
    p = WaypointPath([0.0, 100.0, 100.0], [0.0, 0.0, 100.0])
    assert p.circle_exit((0.0, 0.0), 0.0, 30.0, 500.0) == pytest.approx(30.0, abs=1e-12)
    # around the corner: |(100, t) - (80, 0)| = 30 at t = sqrt(500)
    assert p.circle_exit((80.0, 0.0), 80.0, 30.0, 500.0) == pytest.approx(100.0 + math.sqrt(500.0), abs=1e-12)
    assert p.circle_exit((50.0, 40.0), 50.0, 30.0, 500.0) == 50.0  # the path is outside the circle there
    assert p.circle_exit((0.0, 0.0), 0.0, 30.0, 20.0) == 20.0  # not left before the search's end
    assert p.circle_exit((100.0, 195.0), 280.0, 30.0, 500.0) == pytest.approx(325.0, abs=1e-12)  # beyond W_n
    # a reversal: the path comes back inside the circle after its vertex; the first exit is taken
    rev = WaypointPath([0.0, 100.0, 0.0], [0.0, 0.0, 10.0])
    assert rev.circle_exit((60.0, 0.0), 60.0, 30.0, 500.0) == pytest.approx(90.0, abs=1e-12)


@pytest.mark.parametrize("xs,ys", [([0.0], [0.0]), ([0.0, 1.0, 1.0], [0.0, 2.0, 2.0])])
def test_path_rejects_degenerate(xs, ys):
    with pytest.raises(ValueError):
        WaypointPath(xs, ys)


# --- eq (11): the lateral-acceleration law -----------------------------------------


@pytest.mark.parametrize("radius", [20.0, 70.0, 500.0])
@pytest.mark.parametrize("eta", [0.05, 0.4, 1.2])
@pytest.mark.parametrize("turn", [1.0, -1.0])
def test_l1_on_a_circle_gives_centripetal_acceleration(radius, eta, turn):
    v, theta = 5.0, 0.7  # speed, polar angle of the vehicle on the circle about the origin
    pos = (radius * math.cos(theta), radius * math.sin(theta))
    heading = theta + turn * math.pi / 2  # tangent, counter-clockwise for turn = +1
    tgt_angle = theta + turn * 2 * eta  # target on the circle, chord l = 2 R sin(eta)
    target = (radius * math.cos(tgt_angle), radius * math.sin(tgt_angle))
    chord = math.dist(pos, target)
    assert chord == pytest.approx(2 * radius * math.sin(eta), rel=1e-12)
    a = l1_lateral_acceleration(v, heading, pos, target)
    assert a == pytest.approx(turn * v * v / radius, rel=1e-10)


def test_l1_turns_to_a_target_far_behind_at_the_full_rate():
    # dead astern, 500 m away, l1_min = 100 m: L1 = l1_min (not the distance): a = 2 V^2 / l1_min
    assert l1_lateral_acceleration(4.0, 0.0, (0.0, 0.0), (-500.0, 1e-6), 100.0) == pytest.approx(0.32, rel=1e-9)
    # abeam it is eq (11) with L1 = the distance; in between L1 moves continuously from one to the other
    assert l1_lateral_acceleration(4.0, 0.0, (0.0, 0.0), (0.0, 500.0), 100.0) == pytest.approx(0.064, rel=1e-9)
    a = [
        l1_lateral_acceleration(4.0, 0.0, (0.0, 0.0), (500.0 * math.cos(e), 500.0 * math.sin(e)), 100.0)
        for e in np.linspace(math.pi / 2, math.pi - 1e-6, 200)
    ]
    assert np.all(np.diff(a) > 0.0) and np.max(np.diff(a)) < 0.01


def test_l1_straight_ahead_and_behind():
    assert l1_lateral_acceleration(4.0, 0.0, (0.0, 0.0), (10.0, 0.0)) == 0.0
    # a target 120 deg to the left steers at most a quarter turn: sin(eta) -> 1
    tgt = (10.0 * math.cos(2.0944), 10.0 * math.sin(2.0944))
    assert l1_lateral_acceleration(4.0, 0.0, (0.0, 0.0), tgt) == pytest.approx(2 * 16 / 10.0, rel=1e-12)
    assert l1_lateral_acceleration(4.0, 0.0, (1.0, 1.0), (1.0, 1.0)) == 0.0  # on the target


# --- the LVS on waypoint paths ---------------------------------------------------


def test_straight_leg_stays_on_the_line_and_advances():
    ang = math.atan2(800.0, 600.0)
    d, n = np.array([math.cos(ang), math.sin(ang)]), np.array([-math.sin(ang), math.cos(ang)])
    lvs = LogicVirtualShip(WaypointPath([10.0, 610.0], [-5.0, 795.0]), SPEED, LOOKAHEAD)
    start = np.array([10.0, -5.0])
    for k in range(1, 1001):  # 100 s, 400 m of the 1000 m leg
        st = lvs.step(DT)
        rel = np.array([st.x, st.y]) - start
        assert abs(rel @ n) < 1e-9  # cross-track
        assert rel @ d == pytest.approx(k * SPEED * DT, abs=1e-9)
        assert lvs.distance == pytest.approx(k * SPEED * DT, abs=1e-9)
        assert abs(st.r) < 1e-12 and st.psi == pytest.approx(ang, abs=1e-12) and st.u == SPEED
    assert lvs.progress == pytest.approx(0.4, abs=1e-9) and not lvs.finished


CORNER = ([0.0, 500.0, 500.0], [0.0, 0.0, 500.0])


def expected_yaw_rate(st, sigma):
    """Eq (11) recomputed from the LVS pose with this test's own geometry of the L path:
    the reference point at arc length sigma, L1 = max(distance to it, l) (it is ahead), r = a / u."""
    target = (sigma, 0.0) if sigma <= 500.0 else (500.0, sigma - 500.0)
    eta = wrap_angle(math.atan2(target[1] - st.y, target[0] - st.x) - st.psi)
    return 2.0 * SPEED * math.sin(eta) / max(math.dist(target, (st.x, st.y)), LOOKAHEAD), eta


def test_corner_yaw_rate_is_eq11():
    lvs = LogicVirtualShip(WaypointPath(*CORNER), SPEED, LOOKAHEAD)
    states, sigmas = run_to_end(lvs)
    turning = [(st, sg) for st, sg in zip(states[:-1], sigmas[:-1]) if abs(st.r) > 1e-6]
    assert len(turning) > 300
    for st, sg in turning:
        r, eta = expected_yaw_rate(st, sg)
        assert abs(eta) < math.pi / 2  # the clamp is not active in a normal turn
        assert st.r == pytest.approx(r, rel=1e-9, abs=1e-12)
    r_max = max(st.r for st in states[:-1])
    # the rounded corner: the turn starts when the look-ahead circle reaches the corner
    first = next(st for st in states if st.r > 1e-6)
    assert first.x == pytest.approx(500.0 - LOOKAHEAD, abs=SPEED * DT + 1e-9)
    # a = V^2 / R with R of the rounding at least of the order of the look-ahead
    assert LOOKAHEAD / 2 < SPEED / r_max < LOOKAHEAD
    # the LVS turns left through 90 deg and ends on the second leg
    assert max(st.y for st in states if st.x < 499.0) < LOOKAHEAD
    leg2 = [st for st in states[:-1] if 450.0 < st.y < 499.0]
    assert max(abs(st.x - 500.0) for st in leg2) < 1.0
    assert max(abs(st.psi - math.pi / 2) for st in leg2) < math.radians(1.0)
    # it cuts the corner (never before leg 1) and runs wide of leg 2 by less than 0.15 l
    # (13 m here: L1 = l = 100 m turns at most 2 u / l, a radius of 50 m)
    assert all(st.y >= -1e-9 for st in states[:-1])
    assert max(st.x for st in states[:-1]) - 500.0 < 0.15 * LOOKAHEAD


def test_corner_path_is_an_arc_of_radius_u_over_r():
    lvs = LogicVirtualShip(WaypointPath(*CORNER), SPEED, LOOKAHEAD)
    states, _ = run_to_end(lvs)
    xy = np.array([[st.x, st.y] for st in states])
    checked, r_max = 0, max(st.r for st in states)
    for i in range(1, len(states) - 2):
        st = states[i]
        if st.r < 0.2 * r_max:
            continue  # straight, or the entry where r ramps up (the reference point at PROGRESS_RATE u_d)
        radius = circumradius(xy[i - 1], xy[i], xy[i + 1])
        # lateral acceleration of the fitted arc V^2 / R against u r of the LVS over those steps
        r_mean = np.mean([states[j].r for j in (i - 1, i, i + 1)])
        assert SPEED**2 / radius == pytest.approx(SPEED * r_mean, rel=0.01), i
        checked += 1
    assert checked > 300


def test_corner_yaw_rate_is_continuous():
    lvs = LogicVirtualShip(WaypointPath(*CORNER), SPEED, LOOKAHEAD)
    states, sigmas = run_to_end(lvs)
    r = np.array([st.r for st in states[:-1]])
    # eq (11) with a reference point moving continuously along the path: r changes smoothly
    # (the former leg switch dropped r by 61 % in one step here)
    assert np.max(np.abs(np.diff(r))) < 0.02 * np.max(r)
    assert np.all(np.diff(sigmas) >= 0.0) and np.max(np.diff(sigmas)) <= PROGRESS_RATE * SPEED * DT + 1e-9


def test_lvs_stops_at_the_last_waypoint():
    path = WaypointPath([0.0, 50.0], [0.0, 0.0])
    lvs = LogicVirtualShip(path, SPEED, 20.0)
    states, _ = run_to_end(lvs)
    assert lvs.finished
    assert len(states) - 1 == pytest.approx(50.0 / (SPEED * DT), abs=1)
    end = states[-1]
    assert math.hypot(end.x - 50.0, end.y) <= SPEED * DT + 1e-9
    assert end.u == 0.0 and end.r == 0.0 and lvs.progress == 1.0
    assert lvs.step(DT) == end  # finished: it does not move again
    assert not any(st.u == 0.0 for st in states[:-1])  # it was moving until the end


def test_lvs_stops_at_the_last_waypoint_after_a_corner():
    lvs = LogicVirtualShip(WaypointPath(*CORNER), SPEED, LOOKAHEAD)
    states, _ = run_to_end(lvs)
    assert lvs.finished
    # it stops where W_n is abeam, on leg 2 up to what is left of the corner's overshoot
    # (13 m at the corner, 0.5 m after the 500 m of leg 2)
    assert states[-1].y == pytest.approx(500.0, abs=SPEED * DT + 1e-9)
    assert abs(states[-1].x - 500.0) < 1.0


@pytest.mark.parametrize("lookahead", [20.0, 100.0])
def test_final_heading_is_the_last_leg_heading(lookahead):
    # regression: the reference point collapses onto the end point on the last step, where
    # a = 2 V^2 sin(eta) / dist blows up; the LVS must stop there, not spin round
    lvs = LogicVirtualShip(WaypointPath(*CORNER), SPEED, lookahead)
    states, _ = run_to_end(lvs)
    assert abs(wrap_angle(states[-1].psi - math.pi / 2)) < math.radians(5.0)
    assert abs(states[-1].psi - states[-2].psi) < 2 * SPEED * DT / lookahead * 10


# --- eq (59): the yaw-rate profile ----------------------------------------------


def test_eq59_profile_values():
    assert EQ59(0.0) == pytest.approx(0.005, rel=1e-15)
    assert EQ59(10.0) == pytest.approx(0.005 * math.exp(10.0 / 300.0), rel=1e-15)
    assert EQ59(30.0) == pytest.approx(0.005 * math.exp(0.1), rel=1e-15)  # closed at 30
    assert EQ59(30.0 + 1e-9) == 0.0
    assert EQ59(50.0) == 0.0 and EQ59(70.0) == 0.0
    assert EQ59(100.0) == -0.05 and EQ59(170.0) == -0.05
    assert EQ59(170.5) == 0.0 and EQ59.duration == 170.0


def _psi_eq59(t):
    """Integral of eq (59) by hand."""
    p30 = 1.5 * (math.exp(min(t, 30.0) / 300.0) - 1.0)  # int 0.005 e^(s/300) ds
    return p30 - 0.05 * max(0.0, t - 70.0)


def test_profile_virtual_ship_follows_eq59():
    ship = ProfileVirtualShip(EQ59, 6.0, -1.0, -1.0, 0.0)
    checks = {100: (0.005 * math.exp(10.0 / 300.0), 10.0), 500: (0.0, 50.0), 1000: (-0.05, 100.0)}
    for k in range(1, 1701):
        st = ship.step(DT)
        t = k * DT
        if k in checks:
            r, tt = checks[k]
            assert st.r == pytest.approx(r, rel=1e-9, abs=1e-15), t
            assert ship.t == pytest.approx(tt, abs=1e-9)
        if k % 50 == 0 or k == 1700:  # heading integrates r
            assert st.psi == pytest.approx(_psi_eq59(t), abs=1e-7), t
        assert ship.distance == pytest.approx(6.0 * t, rel=1e-12)
        assert ship.finished == (k == 1700), t
    assert ship.state().u == 0.0 and ship.state().r == 0.0 and ship.progress == 1.0
    # on (70, 170] the LVS moves on a circle of radius u / |r| = 120 m
    # (its position change over the constant-rate part is the chord of that circle)


def test_profile_constant_rate_part_is_a_circle():
    ship = ProfileVirtualShip(EQ59, 6.0, -1.0, -1.0, 0.0)
    pts = []
    for k in range(1, 1701):
        st = ship.step(DT)
        if k >= 710 and k % 100 == 0:
            pts.append((st.x, st.y))
    pts = np.array(pts)
    # centre from the last pose: 120 m to the right of the heading (clockwise turn)
    c = np.array([st.x, st.y]) + 120.0 * np.array([math.sin(st.psi), -math.cos(st.psi)])
    np.testing.assert_allclose(np.hypot(*(pts - c).T), 120.0, rtol=1e-9)


# --- psi_sd: the paper's arctan form --------------------------------------------


def paper_psi_sd(x_sl, y_sl, x_s, y_s):
    """psi_sd = arctan(dy/dx) + [1 - sgn(dx)] sgn(dy) pi / 2, as printed (dx != 0)."""
    dx, dy = x_sl - x_s, y_sl - y_s
    return math.atan(dy / dx) + (1 - np.sign(dx)) * np.sign(dy) * math.pi / 2


def test_desired_heading_matches_the_paper_in_all_quadrants():
    rng = np.random.default_rng(5)
    seen = set()
    for _ in range(400):
        x_s, y_s = rng.uniform(-100, 100, 2)
        dx, dy = rng.uniform(0.01, 50, 2) * rng.choice([-1.0, 1.0], 2)
        seen.add((dx > 0, dy > 0))
        got = desired_heading(x_s + dx, y_s + dy, x_s, y_s)
        assert got == pytest.approx(paper_psi_sd(x_s + dx, y_s + dy, x_s, y_s), abs=1e-12)
        assert -math.pi < got <= math.pi
    assert len(seen) == 4
    # on the axes the printed form divides by zero; atan2 gives the geometric answer
    assert desired_heading(0.0, 5.0, 0.0, 0.0) == pytest.approx(math.pi / 2)
    assert desired_heading(0.0, -5.0, 0.0, 0.0) == pytest.approx(-math.pi / 2)
    assert desired_heading(-5.0, 0.0, 0.0, 0.0) == pytest.approx(math.pi)


def test_state_is_a_frozen_record():
    st = LvsState(1.0, 2.0, 0.5, 4.0, 0.01)
    with pytest.raises(AttributeError):
        st.x = 3.0
