"""Tests of the pure LVA module (Section 3.2, eq 14-15): detour geometry, timing, phases, altitude."""

import math

import numpy as np
import pytest

from usvuav_guidance.lva import (
    LogicVirtualAircraft,
    LvaParams,
    SeparationPath,
    separation_length_closed_form,
)
from usvuav_guidance.lvs import LogicVirtualShip, WaypointPath

# Section 5.1: W1 (0, 2000), W2 (1000, 2000), W3 (2200, 200), W4 (2200, 80); u_d = 4 m/s
WX, WY = [0.0, 1000.0, 2200.0, 2200.0], [2000.0, 2000.0, 200.0, 80.0]
U_D, LOOKAHEAD, DT = 4.0, 100.0, 0.1
MISSION = dict(
    w_start_s_m=1000.0 + 300.0,
    w_end_s_m=1000.0 + 1800.0,
    l_a_m=150.0,
    r_turn_m=30.0,
    w_set_m=1000.0,
    z_set_m=30.0,
    climb_rate_mps=1.0,
    side="left",
    offset_m=(0.0, 0.0),
    rendezvous_radius_m=5.0,
    accel_mps2=0.5,
    yaw_accel_max_rad_s2=0.08,
    smoothing_s=0.0,
    start_max_m=50.0,
)
# a short single-leg path for the phase tests: 800 m along x
SHORT = dict(
    w_start_s_m=100.0,
    w_end_s_m=500.0,
    l_a_m=50.0,
    r_turn_m=10.0,
    w_set_m=200.0,
    z_set_m=10.0,
    climb_rate_mps=2.0,
    side="left",
    offset_m=(0.0, 0.0),
    rendezvous_radius_m=5.0,
    accel_mps2=0.5,
    yaw_accel_max_rad_s2=0.08,
    smoothing_s=0.0,
    start_max_m=50.0,
)


def make(params: dict, wx=WX, wy=WY, speed=U_D, z0=0.0):
    lvs = LogicVirtualShip(WaypointPath(wx, wy), speed, LOOKAHEAD)
    return lvs, LogicVirtualAircraft(lvs, LvaParams(**params), z0=z0)


def run(lvs, lva, uav=None, t_max=2000.0):
    """Step both (LVS first, then the LVA: the stepping contract) until the LVS finishes.

    ``uav(k, prev_state) -> xy or None``: the fake UAV position passed to the LVA.
    Returns the times, the LVA states and the LVS arc length s at each sample.
    """
    states, ts, ss, k = [lva.state()], [0.0], [lvs.s], 0
    while not lvs.finished and k * DT < t_max:
        lvs.step(DT)
        k += 1
        xy = uav(k, states[-1]) if uav else None
        states.append(lva.step(DT, k * DT, xy))
        ts.append(k * DT)
        ss.append(lvs.s)
    return np.array(ts), states, np.array(ss)


def follow(k, prev):
    """A UAV that follows the reference exactly (one sample behind)."""
    return (prev.x, prev.y)


def phase_sequence(states) -> list:
    """The phases in the order they came, each once per stretch."""
    seq = [states[0].phase]
    for st_ in states[1:]:
        if st_.phase != seq[-1]:
            seq.append(st_.phase)
    return seq


# --- geometry ----------------------------------------------------------------


@pytest.mark.parametrize("side", ["left", "right"])
def test_separation_length_is_eq15(side):
    p = LvaParams(**{**MISSION, "side": side})
    lvs, lva = make({**MISSION, "side": side})
    closed = separation_length_closed_form(p.l_a_m, p.l_w, p.r_turn_m)
    assert closed == pytest.approx(2 * 150 + 1500 + (2 * math.pi - 8) * 30, rel=1e-12)
    # integrate |d point / d sigma| on a fine grid (chords of 0.05 m)
    det = lva.detour
    sig = np.linspace(0.0, det.length, 40001)
    pts = np.array([det.point_at(s) for s in sig])
    speed = np.hypot(*np.diff(pts, axis=0).T) / np.diff(sig)
    assert np.all(np.abs(speed - 1.0) < 1e-3)  # exact arc-length parameterisation
    assert np.sum(np.hypot(*np.diff(pts, axis=0).T)) == pytest.approx(closed, rel=0.005)
    assert lva.separation_length() == pytest.approx(closed, rel=1e-9)
    # the paper's assumption: a rectangle of 2 L_a + L_w with corners that shorten it a little
    assert closed == pytest.approx(2 * p.l_a_m + p.l_w, rel=0.05)
    assert lva.separation_speed() == pytest.approx(closed / (p.l_w / U_D), rel=1e-12)
    # ends on the path at W_start and W_end, leaving and rejoining along the leg
    path = lvs.path
    np.testing.assert_allclose(det.point_at(0.0), path.point_at(p.w_start_s_m), atol=1e-9)
    np.testing.assert_allclose(det.point_at(det.length), path.point_at(p.w_end_s_m), atol=1e-6)
    for s in (0.0, det.length):
        assert math.cos(det.heading_at(s) - path.leg_heading(1)) == pytest.approx(1.0, abs=1e-12)


def test_heading_and_curvature_match_the_points():
    det = SeparationPath((0.0, 0.0), 0.3, 400.0, 60.0, 15.0, 1.0, 200.0)
    h = 1e-4
    for s in np.linspace(0.5, det.length - 0.5, 301):
        d = (det.point_at(s + h) - det.point_at(s - h)) / (2 * h)
        assert math.atan2(d[1], d[0]) == pytest.approx(
            math.atan2(math.sin(det.heading_at(s)), math.cos(det.heading_at(s))), abs=1e-6
        )
        dpsi = (det.heading_at(s + h) - det.heading_at(s - h)) / (2 * h)
        if abs(det.curvature_at(s + h) - det.curvature_at(s - h)) < 1e-12:  # not at a joint
            assert dpsi == pytest.approx(det.curvature_at(s), abs=1e-9)
    assert {round(abs(k), 9) for k in (q.kappa for q in det.primitives)} == {0.0, round(1 / 15.0, 9)}


@pytest.mark.parametrize("side, sign", [("left", 1.0), ("right", -1.0)])
def test_detour_on_requested_side(side, sign):
    lvs, lva = make({**MISSION, "side": side})
    d = lvs.path.directions[1]
    p0 = lvs.path.point_at(MISSION["w_start_s_m"])
    sig = np.linspace(0.0, lva.detour.length, 2001)
    rel = np.array([lva.detour.point_at(s) for s in sig]) - p0
    cross = d[0] * rel[:, 1] - d[1] * rel[:, 0]  # > 0: left of the direction of travel
    assert np.all(sign * cross[1:-1] > 0.0)
    assert max(sign * cross) == pytest.approx(MISSION["l_a_m"], rel=1e-9)  # out L_a
    # along-track it spans exactly L_w
    along = rel @ d
    assert along.min() == pytest.approx(0.0, abs=1e-6)
    assert along.max() == pytest.approx(MISSION["w_end_s_m"] - MISSION["w_start_s_m"], abs=1e-6)


def test_psi_ad_is_the_line_of_sight():
    from usvuav_control.heading import heading_reference, heading_references

    def psi_ad(x_al, y_al, x_a, y_a):
        return heading_reference(x_al, y_al, 0.3, x_a, y_a, 0.5)

    assert psi_ad(1.0, 1.0, 0.0, 0.0) == pytest.approx(math.pi / 4)
    assert psi_ad(-1.0, 0.0, 0.0, 0.0) == pytest.approx(math.pi)
    assert psi_ad(-1.0, -1.0, 0.0, 0.0) == pytest.approx(-3 * math.pi / 4)  # the sgn terms of eq (15)
    assert psi_ad(0.2, 0.2, 0.0, 0.0) == 0.3  # within los_distance: the LVA's own heading
    lva = np.array([[1.0, 1.0, 30.0, 0.3], [-1.0, 0.0, 30.0, 0.3], [0.2, 0.2, 30.0, 0.3]])
    np.testing.assert_allclose(heading_references(lva, np.zeros((3, 2)), 0.5), [math.pi / 4, math.pi, 0.3])


# --- the Section 5.1 mission -----------------------------------------------


def test_mission_reaches_w_end_together():
    lvs, lva = make(MISSION)
    ts, states, ss = run(lvs, lva, follow)
    i = int(np.argmax(ss >= MISSION["w_end_s_m"]))  # first sample with the LVS at W_end
    assert ss[i] >= MISSION["w_end_s_m"] > ss[i - 1]
    t_lvs_w_end = ts[i]
    t_detour_end = lva.event_time("detour_end")  # sigma reached the detour's length
    assert t_detour_end is not None
    assert abs(t_detour_end - t_lvs_w_end) <= 5.0
    assert lva.event_time("w_end") == pytest.approx(t_lvs_w_end, abs=DT + 1e-9)  # (or the detour's end)
    # the LVS covers L_w at u_sl on the straight leg
    i0 = int(np.argmax(ss >= MISSION["w_start_s_m"]))
    assert t_lvs_w_end - ts[i0] == pytest.approx(1500.0 / U_D, abs=1.0)
    # where the LVA is then: at W_end (within a few metres)
    w_end = lvs.path.point_at(MISSION["w_end_s_m"])
    assert math.hypot(states[i].x - w_end[0], states[i].y - w_end[1]) < 3.0
    # W_end well before the path's end, and the detour flown at the eq (15) speed
    assert ts[-1] - t_lvs_w_end > 60.0
    sep = np.array([s.u for s in states if s.phase in ("separate", "survey", "return")])
    # eq (15)'s u_al, reached from u_sl at accel_mps2 (the lag caught up by the sync, 1 % faster at most)
    assert np.median(sep) == pytest.approx(lva.separation_speed(), rel=1e-3)
    assert sep[0] <= U_D + lva.params.accel_mps2 * DT and sep.max() <= 1.01 * lva.separation_speed()
    assert np.max(np.abs(np.diff(sep))) <= lva.params.accel_mps2 * DT * (1 + 1e-9)
    assert lva.separation_speed() > U_D


def test_reference_is_continuous_and_velocity_consistent():
    lvs, lva = make({**MISSION, "offset_m": (6.0, -4.0)})
    ts, states, _ = run(lvs, lva, follow)
    xy = np.array([(s.x, s.y) for s in states])
    v = np.array([(s.vx, s.vy) for s in states])
    step = np.hypot(*np.diff(xy, axis=0).T)
    assert step.max() <= lva.separation_speed() * DT * 1.05  # no jumps at W_start or W_end
    # the reported velocity is the derivative of the reported position
    fd = np.diff(xy, axis=0) / DT
    mid = 0.5 * (v[1:] + v[:-1])
    assert np.percentile(np.hypot(*(fd - mid).T), 99) < 0.05


# --- phases ------------------------------------------------------------------


def test_phases_in_order_on_short_path():
    lvs, lva = make(SHORT, wx=[0.0, 800.0], wy=[0.0, 0.0], speed=10.0)
    ts, states, _ = run(lvs, lva, follow)
    assert phase_sequence(states) == ["accompany", "separate", "survey", "return", "rendezvous", "accompany"]
    pt = lva.phase_times
    assert pt["accompany"] == 0.0
    order = ["accompany", "separate", "survey", "return", "rendezvous", "accompany_again"]
    assert [pt[k] for k in order] == sorted(pt[k] for k in order)
    assert pt["separate"] == pytest.approx(100.0 / 10.0, abs=DT + 1e-9)  # the LVS at W_start
    assert pt["rendezvous"] == pytest.approx(500.0 / 10.0, abs=DT + 1e-9)  # the LVS at W_end
    # survey: the middle W_set of the parallel leg, flown at u_al
    u_al = lva.separation_speed()
    assert pt["return"] - pt["survey"] == pytest.approx(200.0 / u_al, abs=2 * DT)
    for s in states:
        if s.phase == "survey":
            assert s.y == pytest.approx(50.0, abs=1e-9)  # on the line L_a from the path
            assert 150.0 <= s.x <= 450.0  # centred: (400 - 200) / 2 from the parallel leg ends
    names = [e.name for e in lva.events if e.name != "altitude_reached"]
    assert names == ["w_start", "target_area_entered", "target_area_left", "detour_end", "w_end", "rendezvous_complete"]


def test_rendezvous_waits_for_the_uav():
    lvs, lva = make(SHORT, wx=[0.0, 800.0], wy=[0.0, 0.0], speed=10.0)
    parked = (300.0, 200.0)  # far from everything, until t = 60 s, then on the reference

    def uav(k, prev):
        return parked if k * DT < 60.0 else (prev.x, prev.y)

    run(lvs, lva, uav)
    assert lva.phase_times["rendezvous"] == pytest.approx(50.0, abs=DT + 1e-9)
    assert lva.phase_times["accompany_again"] == pytest.approx(60.0, abs=2 * DT)
    # without a UAV position the rendezvous cannot complete
    lvs2, lva2 = make(SHORT, wx=[0.0, 800.0], wy=[0.0, 0.0], speed=10.0)
    run(lvs2, lva2, None)
    assert lva2.phase == "rendezvous" and "accompany_again" not in lva2.phase_times


def test_stepping_contract_is_enforced():
    lvs, lva = make(SHORT, wx=[0.0, 800.0], wy=[0.0, 0.0], speed=10.0)
    with pytest.raises(RuntimeError, match="step the LVS exactly once"):
        lva.step(DT, DT)  # LVS not stepped
    lvs, lva = make(SHORT, wx=[0.0, 800.0], wy=[0.0, 0.0], speed=10.0)
    lvs.step(DT)
    lvs.step(DT)
    with pytest.raises(RuntimeError, match="step the LVS exactly once"):
        lva.step(DT, DT)  # stepped twice
    lvs, lva = make(SHORT, wx=[0.0, 800.0], wy=[0.0, 0.0], speed=10.0)
    lvs.step(DT)
    s = lva.step(DT, DT)
    assert s == lva.state()  # state() does not step
    assert lva.state() == s


# --- altitude ----------------------------------------------------------------


def test_altitude_climbs_at_rate_then_holds():
    lvs, lva = make(SHORT, wx=[0.0, 800.0], wy=[0.0, 0.0], speed=10.0, z0=1.0)
    ts, states, _ = run(lvs, lva, follow)
    z = np.array([s.z for s in states])
    vz = np.array([s.vz for s in states])
    # z0 = 1 m to z_set = 10 m at z_dot_set = 2 m/s (eq 14), reached and left at accel_mps2 = 0.5:
    # 4 s up to 2 m/s (4 m), 0.5 s at it (1 m), 4 s down (4 m): z_set after 8.5 s
    a = SHORT["accel_mps2"]
    assert np.all(np.diff(z) >= 0.0) and np.max(vz) == pytest.approx(2.0, abs=1e-9)
    # (at z_set the discrete u^2 = 2 a gap law leaves at most 2 a dt for the last sample)
    assert np.max(np.abs(np.diff(vz))) <= 2 * a * DT + 1e-9
    t_reached = lva.event_time("altitude_reached")
    assert t_reached == pytest.approx(8.5, abs=0.5)
    assert np.all(z[ts >= t_reached] == 10.0) and np.all(vz[ts > t_reached] == 0.0)  # held from then on


# --- parameters --------------------------------------------------------------


@pytest.mark.parametrize(
    "change, name",
    [
        (dict(w_start_s_m=2900.0), "w_start_s_m"),  # after W_end
        (dict(l_a_m=0.0), "l_a_m"),
        (dict(l_a_m=-50.0), "l_a_m"),
        (dict(z_set_m=0.0), "z_set_m"),
        (dict(climb_rate_mps=0.0), "climb_rate_mps"),
        (dict(w_set_m=1500.0 - 2 * 30.0 + 1.0), "w_set_m"),  # longer than L_w - 2 r_turn
        (dict(r_turn_m=80.0), "r_turn_m"),  # > L_a / 2
        (dict(w_end_s_m=3270.0), "w_end_s_m"),  # closer than r_turn to W4, the path's end
        (dict(w_start_s_m=1010.0), "w_start_s_m"),  # closer than r_turn to W2
        (dict(side="up"), "side"),
        (dict(rendezvous_radius_m=0.0), "rendezvous_radius_m"),
    ],
)
def test_bad_parameters_raise(change, name):
    with pytest.raises(ValueError, match=name):
        make({**MISSION, **change})


def test_r_turn_limited_by_l_w():
    with pytest.raises(ValueError, match="r_turn_m"):
        LvaParams(**{**SHORT, "w_end_s_m": 130.0, "l_a_m": 200.0, "r_turn_m": 10.0}).validate()


def test_from_config_round_trip_and_errors():
    cfg = {**MISSION, "offset_m": [1.0, 2.0]}
    p = LvaParams.from_config(cfg)
    assert p.offset_m == (1.0, 2.0) and p.side == "left" and p.l_w == 1500.0
    p.validate(WaypointPath(WX, WY))
    with pytest.raises(KeyError, match="l_a_m"):
        LvaParams.from_config({k: v for k, v in cfg.items() if k != "l_a_m"})
    with pytest.raises(KeyError, match="bogus"):
        LvaParams.from_config({**cfg, "bogus": 1})
    LvaParams().validate(WaypointPath(WX, WY))  # the defaults fit the Section 5.1 mission


# --- a window across a corner of the ship's path ------------------------------

BEND = ([0.0, 800.0, 800.0 + 900.0 * math.cos(0.7)], [0.0, 0.0, 900.0 * math.sin(0.7)])  # 40 deg left at W2
ACROSS = dict(
    w_start_s_m=300.0,
    w_end_s_m=1300.0,
    l_a_m=120.0,
    r_turn_m=30.0,
    w_set_m=600.0,
    z_set_m=20.0,
    climb_rate_mps=2.0,
    side="left",
    offset_m=(0.0, 0.0),
    rendezvous_radius_m=5.0,
)


def distance_to_polyline(pt, wx, wy):
    best = math.inf
    for x0, y0, x1, y1 in zip(wx, wy, wx[1:], wy[1:]):
        d = np.array([x1 - x0, y1 - y0])
        t = min(max(float((np.asarray(pt) - (x0, y0)) @ d) / float(d @ d), 0.0), 1.0)
        best = min(best, math.dist(pt, (x0 + t * d[0], y0 + t * d[1])))
    return best


@pytest.mark.parametrize("side", ["left", "right"])  # the detour inside the turn, and outside it
def test_detour_across_a_corner_keeps_l_a_from_the_path(side):
    lvs, lva = make({**ACROSS, "side": side}, *BEND)
    det, path = lva.detour, lvs.path
    np.testing.assert_allclose(det.point_at(0.0), path.point_at(300.0), atol=1e-9)
    np.testing.assert_allclose(det.point_at(det.length), path.point_at(1300.0), atol=1e-6)
    assert math.cos(det.heading_at(0.0) - path.leg_heading(0)) == pytest.approx(1.0, abs=1e-12)
    assert math.cos(det.heading_at(det.length) - path.leg_heading(1)) == pytest.approx(1.0, abs=1e-12)
    sig = np.linspace(0.0, det.length, 4001)
    pts = np.array([det.point_at(x) for x in sig])
    assert np.all(np.abs(np.hypot(*np.diff(pts, axis=0).T) / np.diff(sig) - 1.0) < 1e-3)  # no gap, no jump
    # the parallel leg (between the in-turns) keeps at least L_a from the path, exactly L_a on its straights
    par = [(x, pt) for x, pt in zip(sig, pts) if det.primitives[3].sigma0 <= x <= det.primitives[-3].sigma0]
    dist = np.array([distance_to_polyline(pt, *BEND) for _, pt in par])
    assert dist.min() == pytest.approx(120.0, abs=1e-6) and dist.max() < 120.0 * 1.2
    # the survey runs as on a straight window: the phases in order, the UAV back on time
    ts, states, ss = run(lvs, lva, follow)
    assert phase_sequence(states) == ["accompany", "separate", "survey", "return", "rendezvous", "accompany"]
    assert abs(lva.event_time("detour_end") - lva.event_time("w_end")) <= 5.0
    assert lva.separation_speed() == pytest.approx(det.length / (1000.0 / U_D), rel=1e-12)


def bend(turn_deg):
    a = math.radians(turn_deg)
    return [0.0, 800.0, 800.0 + 900.0 * math.cos(a)], [0.0, 0.0, 900.0 * math.sin(a)]


@pytest.mark.parametrize(
    "turn_deg, side, match",
    [
        (100.0, "left", "turn of 100 deg at W_2, too sharp for it: .* lacks"),  # inside: the offset legs
        (150.0, "left", "turn of 150 deg at W_2, too sharp for it"),  # cross before the corners fit
        (180.0, "left", "reversal at W_2"),
    ],
)
def test_window_across_a_sharp_turn_is_refused(turn_deg, side, match):
    params = LvaParams(**{**ACROSS, "side": side, "w_start_s_m": 650.0, "w_end_s_m": 1000.0, "w_set_m": 50.0})
    with pytest.raises(ValueError, match=match):
        params.validate(WaypointPath(*bend(turn_deg)))


def test_window_outside_a_sharp_turn_fits():
    # outside the turn the detour goes round the corner at L_a: any turn fits, up to a reversal
    for turn in (60.0, 150.0, 179.0):
        LvaParams(**{**ACROSS, "side": "right", "w_start_s_m": 650.0, "w_end_s_m": 1000.0, "w_set_m": 50.0}).validate(
            WaypointPath(*bend(turn))
        )


# --- the reference smoother ---------------------------------------------------------------


def test_smoother_passes_constant_acceleration_and_spreads_its_steps():
    """y = x - H^3 x keeps any quadratic in t exactly (1 - F has a triple zero at z = 1) and turns
    a step of the acceleration into a continuous one: its largest jerk about dt / (2 tau) of the
    step's, its largest offset from the input a fraction of a metre."""
    from usvuav_guidance.lva import ReferenceSmoother

    t = np.arange(600) * DT
    quad = 3.0 + 4.0 * t + 0.25 * t**2
    sm = ReferenceSmoother(2.0, DT, [quad[0]], [4.0])
    y = np.array([quad[0]] + [sm([v])[0] for v in quad[1:]])
    # (it starts in the steady state of constant velocity: the quadratic's 0.5 m/s^2 is a transient
    # of a few tau, then it is kept exactly)
    late = t > 40.0
    np.testing.assert_allclose(y[late], quad[late], rtol=0, atol=1e-6)
    a = 0.6  # the detour's lateral acceleration where an arc begins
    x = 4.0 * t + np.where(t > 10.0, 0.5 * a * (t - 10.0) ** 2, 0.0)
    sm = ReferenceSmoother(2.0, DT, [0.0], [4.0])
    y = np.array([0.0] + [sm([v])[0] for v in x[1:]])
    acc = np.diff(y, 2) / DT**2
    jerk = np.abs(np.diff(acc)) / DT
    assert np.max(jerk) < 0.15 * a / DT  # the raw input's jerk is a / dt in one sample
    assert np.max(acc) < 1.3 * a and np.min(acc) > -1e-9  # no sign change, a bounded overshoot
    assert np.max(np.abs(y - x)) < 1.0 and abs(y[-1] - x[-1]) < 1e-3  # and it converges back


# --- a reference without steps: the blends and the heading governor ------------------------


def _second_differences(states):
    xy = np.array([(s.x, s.y) for s in states])
    v = np.diff(xy, axis=0) / DT
    return xy, v, np.diff(v, axis=0) / DT


def test_clean_start_blend_joins_the_accompany_point_without_a_step():
    """The LVA begins on the drone (20 m off, at rest, heading 90 deg off) and joins the accompany
    point on the quintic blend: its position, velocity and acceleration continuous (no sample's
    acceleration beyond 2 accel_mps2, the two terms together), its heading within the yaw
    acceleration bound, and exactly the accompany reference once the blend's T has passed."""
    p = dict(MISSION, offset_m=(0.0, 0.0))
    lvs = LogicVirtualShip(WaypointPath(WX, WY), U_D, LOOKAHEAD)
    lva = LogicVirtualAircraft(lvs, LvaParams(**p), start=(-20.0, 2000.0, math.pi / 2, 0.0, 0.0))
    s0 = lva.state()
    assert (s0.x, s0.y, s0.psi) == pytest.approx((-20.0, 2000.0, math.pi / 2))
    states, gap = [s0], []
    for k in range(1, 2000):  # 200 s: the blend, then the accompany reference on the first leg
        lvs.step(DT)
        st = lva.step(DT, k * DT, (states[-1].x, states[-1].y))
        states.append(st)
        ls = lvs.state()
        gap.append(math.hypot(st.x - ls.x, st.y - ls.y))
    xy, v, acc = _second_differences(states)
    a = p["accel_mps2"]
    assert np.max(np.hypot(*acc.T)) <= 2 * a * 1.05
    assert np.hypot(*v[0]) <= 2 * a * DT  # it starts at rest
    T = max(math.sqrt(6 * 20.0 / a), 4 * U_D / a)  # g0 = 20 m, dv0 at most u_sl
    k_T = int(math.ceil(T / DT)) + 1
    assert gap[0] > 19.0 and max(gap[k_T:]) < 1e-9  # on the accompany point once T has passed
    psi = np.unwrap([st.psi for st in states])
    assert np.max(np.abs(np.diff(psi, 2) / DT**2)) <= p["yaw_accel_max_rad_s2"] * (1 + 1e-9)
    assert abs(math.remainder(states[-1].psi, math.tau)) < math.radians(0.5)  # on the leg's heading (east)


def test_heading_governor_turns_within_its_bound_and_lags_no_position():
    """Where the detour's arcs begin the path's heading rate steps (0 -> u / r_turn); psi_al follows
    within yaw_accel_max while x, y stay on the detour (the heading does not move the position)."""
    lvs, lva = make(SHORT, wx=[0.0, 800.0], wy=[0.0, 0.0], speed=10.0, z0=10.0)
    ts, states, _ = run(lvs, lva, follow)
    psi = np.unwrap([st.psi for st in states])
    r = np.diff(psi) / DT
    assert np.max(np.abs(np.diff(r) / DT)) <= SHORT["yaw_accel_max_rad_s2"] * (1 + 1e-9)
    path_heading = np.unwrap([math.atan2(st.vy, st.vx) for st in states[1:]])
    assert np.max(np.abs(path_heading - psi[1:])) > math.radians(2.0)  # it did lag: the check can fail
    ts2, states2, _ = run(
        *make({**SHORT, "yaw_accel_max_rad_s2": 100.0}, wx=[0.0, 800.0], wy=[0.0, 0.0], speed=10.0, z0=10.0), follow
    )
    np.testing.assert_allclose([(s.x, s.y) for s in states], [(s.x, s.y) for s in states2], atol=1e-9)
