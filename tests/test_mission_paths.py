"""The whole system on paths of the user's own, ROS-free (usvuav_sim.run.closed_loop): the ship on a
lawnmower survey, the drone's separation window across a corner, and the stall watchdog."""

import math

import numpy as np
import pytest

from usvuav_guidance.watchdog import StallLimits, StallWatchdog
from usvuav_msgs_py.params import load_config
from usvuav_sim.run.closed_loop import ClosedLoop


def test_ship_survey_completes_without_saturation():
    cfg = load_config("ship_survey")
    loop = ClosedLoop(cfg)
    log = loop.run()
    g, c = cfg["guidance"], cfg["usv_controller"]
    assert log.finished and not loop.stalled
    end = (g["usv.waypoints_x"][-1], g["usv.waypoints_y"][-1])
    assert math.dist(log.ship[-1, :2], end) <= cfg["plant"]["usv.completion_radius_m"]
    z_se = np.hypot(*(log.ship[:, :2] - log.lvs[:, :2]).T)
    assert z_se.max() < 2.0 * g["usv.start_ahead_m"]  # the ship keeps up through all 8 corners
    assert np.abs(log.usv_raw[:, 1]).max() < c["tau_r_max"] and log.usv_raw[:, 0].max() < c["tau_u_max"]
    r = log.lvs[:, 4]
    assert np.abs(r).max() <= 2 * g["usv.u_d"] / g["usv.lookahead_m"]
    assert np.abs(np.diff(r)).max() <= g["usv.yaw_accel_max_rad_s2"] * cfg["plant"]["control_period_s"] + 1e-12


@pytest.mark.parametrize("side", ["left", "right"])  # outside the corner, and inside it
def test_drone_separates_across_a_corner_and_meets_the_ship_again(side):
    turn = math.radians(-40.0)  # the ship turns right by 40 deg at s = 1000 m
    cfg = load_config(
        "mission",
        {
            "/**": {"uav_enabled": True},
            "guidance": {
                "usv": {
                    "waypoints_x": [0.0, 1000.0, 1000.0 + 1500.0 * math.cos(turn)],
                    "waypoints_y": [2000.0, 2000.0, 2000.0 + 1500.0 * math.sin(turn)],
                },
                "uav": {"w_start_s_m": 700.0, "w_end_s_m": 1900.0, "w_set_m": 600.0, "side": side},
            },
        },
    )
    loop = ClosedLoop(cfg)
    log = loop.run()
    lva = loop.lva
    assert log.finished and not loop.stalled
    times = lva.phase_times
    assert list(times) == ["accompany", "separate", "survey", "return", "rendezvous", "accompany_again"]
    assert list(times.values()) == sorted(times.values())
    assert lva.completed  # the rendezvous closed
    # the detour and the ship reach W_end together, so the reference does not jump there; it keeps
    # in step with the LVS's progress, which runs ahead where the LVS cuts the corner, within 10 %
    assert abs(lva.event_time("detour_end") - lva.event_time("w_end")) <= 1.0
    step = np.hypot(*np.diff(log.lva[:, :2], axis=0).T)
    assert step.max() <= 1.1 * lva.separation_speed() * cfg["plant"]["control_period_s"]
    track = np.hypot(*(log.uav[:, :2] - log.lva[:, :2]).T)
    assert np.mean(track) < 1.0


def test_watchdog_names_what_stalled_and_where():
    lim = StallLimits(timeout_s=60.0, min_progress_m=1.0, distance_m=50.0)
    dog = StallWatchdog(lim)
    for k in range(600):  # 60 s of an LVS that creeps 0.1 m per 10 s, 3 m off the path, the ship beside it
        assert dog.update(0.1 * k, 120.0 + 0.001 * k, 3.0, 0.2, (10.0, 20.0), (5.0, 20.0), 900.0) is None
    why = dog.update(60.0, 120.6, 3.0, 0.2, (10.0, 20.0), (5.0, 20.0), 900.0)
    assert why.startswith("the LVS's progress stalled") and "s = 120.6 m of 900.0 m, 3.0 m off the path" in why
    assert "(10.0, 20.0)" in why
    # circling: s stuck, the distance from the path swinging between 10 and 90 m and the angle to the
    # reference point between 0.2 and 3 rad, never below their least
    dog = StallWatchdog(lim)
    whys = [
        dog.update(
            0.1 * k, 50.0, 50.0 - 40.0 * math.cos(0.05 * k), 1.6 - 1.4 * math.cos(0.05 * k), (0.0, 0.0), (0.0, 0.0)
        )
        for k in range(700)
    ]
    assert whys[-1] is not None and whys.index(next(w for w in whys if w)) * 0.1 == pytest.approx(60.0, abs=1.5)
    # closing in on the path (s stuck at 0 while the LVS runs 400 m to it), or swinging wide round a
    # hairpin (s stuck, 90 s away from the path while turning toward its reference point), is progress
    dog = StallWatchdog(lim)
    assert all(dog.update(0.1 * k, 0.0, 400.0 - 0.4 * k, 0.1, (0.0, 0.0), (0.0, 0.0)) is None for k in range(1000))
    dog = StallWatchdog(lim)
    assert all(
        dog.update(0.1 * k, 0.0, 0.2 * k, math.pi * (1 - k / 900), (0.0, 0.0), (0.0, 0.0)) is None for k in range(900)
    )
    dog = StallWatchdog(lim)
    for k in range(600):  # the LVS runs on at 4 m/s, the ship 80 m behind it at the same speed
        s = 0.4 * k
        assert dog.update(0.1 * k, s, 0.0, 0.0, (s, 0.0), (s - 80.0, 0.0)) is None
    why = dog.update(60.0, 240.0, 0.0, 0.0, (240.0, 0.0), (160.0, 0.0))
    assert why.startswith("the ship fell behind: 80.0 m from the LVS") and "ship at (160.0, 0.0) m" in why
    # a ship that closes in, however slowly, or stays within the bound, is not stalled
    dog = StallWatchdog(lim)
    for k in range(2000):
        s = 0.4 * k
        assert dog.update(0.1 * k, s, 0.0, 0.0, (s, 0.0), (s - 80.0 + 0.02 * k, 0.0)) is None


def test_a_window_ending_in_the_lvs_stop_is_refused():
    from usvuav_msgs_py.params import ConfigError
    from usvuav_sim.run.system import load_system_config

    # decel 0.1 m/s^2: the LVS stops over the last 4^2 / 0.2 = 80 m of the 2 km path
    over = {
        "/**": {"uav_enabled": True},
        "plant": {
            "usv": {"initial_state": [-10.0, 1.0, 0.0, 0.0, 0.0, 0.0]},  # (the path starts at W_1 = 0, 0)
            "uav": {"initial_state": [-5.0, 5.0, 0.0, 0.0, 0.0, 0.0]},
        },
        "guidance": {
            "usv": {"waypoints_x": [0.0, 2000.0], "waypoints_y": [0.0, 0.0], "decel_mps2": 0.1},
            "uav": {"w_start_s_m": 500.0, "w_end_s_m": 1950.0},
        },
    }
    with pytest.raises(
        ConfigError, match=r"guidance\.uav\.w_end_s_m = 1950 m lies in the LVS's stop .* must be <= 1920 m"
    ):
        load_system_config("mission", over)
    over["guidance"]["uav"]["w_end_s_m"] = 1900.0
    load_system_config("mission", over)
    # a speed whose stop leaves no room before the window: the fix named is the speed
    over["guidance"]["usv"]["u_d"] = 20.0  # stops over 20^2 / 0.2 = 2000 m: the whole path
    with pytest.raises(
        ConfigError,
        match=r"this window, from w_start_s_m = 500 m, cannot end before it: lower usv\.u_d \(at most 4\.47 m/s",
    ):
        load_system_config("mission", over)
