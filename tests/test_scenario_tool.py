"""`usvuav-scenario new` writes a scenario that runs: the ship at W_1 along the first leg, the drone on
board with its window on the longest leg; every key it sets carries its meaning and range; what cannot
work is refused in one line (exit 2). ROS-free: the closed loop of the cores."""

import math
import re
import subprocess
import sys

import pytest
import yaml

from usvuav_sim.run import scenario as S
from usvuav_sim.run.closed_loop import ClosedLoop
from usvuav_sim.run.system import load_system_config

CLI = [sys.executable, "-m", "usvuav_sim.run.scenario"]


def _new(tmp_path, waypoints, *extra, name="mine.yaml"):
    out = tmp_path / name
    p = subprocess.run(
        [*CLI, "new", "--waypoints", waypoints, "--out", str(out), *extra], capture_output=True, text=True, timeout=120
    )
    return p, out


def test_every_key_it_sets_says_what_it_means_and_what_is_allowed(tmp_path):
    p, out = _new(tmp_path, "0,0 800,0 800,600 1400,600", "--drone")
    assert p.returncode == 0, p.stderr
    lines = out.read_text().splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"^( *)([a-z_]+): (\S.*)$", line)
        if m and not line.lstrip().startswith("description"):
            above = lines[i - 1].strip()
            assert above.startswith("#"), f"{line!r} has no comment above it"
            block = [ln.strip() for ln in lines[:i] if ln.strip().startswith("#")][-4:]
            assert any(w in " ".join(block) for w in ("finite", "one of", "bool", "list of")), line
    doc = yaml.safe_load(out.read_text())
    g = doc["guidance"]["ros__parameters"]
    assert g["usv"]["waypoints_x"] == [0.0, 800.0, 800.0, 1400.0] and doc["/**"]["ros__parameters"]["uav_enabled"]
    ship = doc["plant"]["ros__parameters"]["usv"]["initial_state"]
    assert ship[:3] == [0.0, 0.0, 0.0]


def test_the_ship_starts_at_w1_along_the_first_leg_and_the_window_is_on_the_longest_leg(tmp_path):
    """A path whose first leg points north-east and whose longest leg is the third: the scenario it
    writes sails W_1..W_4 in order (no join leg) and the drone goes through every phase, its window on
    leg 3, eq (15)'s detour speed no higher than the paper mission's."""
    p, out = _new(tmp_path, "0,0 300,300 300,500 1100,500", "--drone")
    assert p.returncode == 0, p.stderr
    cfg = load_system_config(str(out))
    assert cfg["plant"]["usv.initial_state"][2] == pytest.approx(45.0)
    g = cfg["guidance"]
    cum = [0.0, 300 * math.sqrt(2), 300 * math.sqrt(2) + 200, 300 * math.sqrt(2) + 1000]
    assert cum[2] < g["uav.w_start_s_m"] < g["uav.w_end_s_m"] < cum[3]
    loop = ClosedLoop(cfg)
    assert loop.lvs.join_m == 0.0
    log = loop.run()
    assert log.finished and [i for i, _ in loop.lvs.passed] == [1, 2, 3, 4]
    assert list(loop.lva.phase_times) == ["accompany", "separate", "survey", "return", "rendezvous", "accompany_again"]
    paper = S._eq15_speed(200.0, 1500.0, 40.0, 4.0)
    assert loop.lva.u_al_sep <= paper + 1e-9


def test_a_leg_too_short_for_the_drone_is_refused_with_the_length_it_needs(tmp_path):
    p, out = _new(tmp_path, "0,0 400,0", "--drone")
    assert p.returncode == 2 and not out.exists()
    m = re.fullmatch(
        r"usvuav-scenario: --drone: the longest leg \(leg 1, W_1 -> W_2, 400 m\) is too short for the "
        r"drone's separation window: a leg of at least (\d+) m is needed \(r_turn_m = 40 m\), or leave "
        r"the drone out",
        p.stderr.strip(),
    )
    assert m, p.stderr
    need = int(m.group(1))
    assert _new(tmp_path, f"0,0 {need + 2 * S.ROUND_M:g},0", "--drone", name="ok.yaml")[0].returncode == 0
    assert _new(tmp_path, "0,0 400,0", name="alone.yaml")[0].returncode == 0  # the ship alone: any leg


@pytest.mark.parametrize(
    "waypoints, message",
    [
        ("0,0", r"--waypoints: 1 point\(s\) given: a path needs at least two"),
        ("0,0 a,1", r"--waypoints: W_2 = 'a,1' is not allowed: must be x,y in m"),
        ("0,0 5,5 5,5", r"--waypoints: W_2 and W_3 are both \(5, 5\): consecutive waypoints must differ"),
        ("0,0 nan,1", r"--waypoints: W_2 = 'nan,1' is not allowed: must be finite"),
    ],
)
def test_a_path_that_cannot_be_sailed_is_refused_in_one_line(tmp_path, waypoints, message):
    p, out = _new(tmp_path, waypoints)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and not out.exists()
    assert re.search(message, p.stderr), p.stderr


def test_an_existing_file_is_kept_unless_forced(tmp_path):
    (tmp_path / "mine.yaml").write_text("# mine\n")
    p, out = _new(tmp_path, "0,0 600,0")
    assert p.returncode == 2 and "the file exists (--force to overwrite it)" in p.stderr
    assert out.read_text() == "# mine\n"
    assert _new(tmp_path, "0,0 600,0", "--force")[0].returncode == 0 and "waypoints_x" in out.read_text()


def test_check_is_run_sh_check(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("guidance:\n  ros__parameters:\n    usv:\n      waypoints_z: [0.0, 1.0]\n")
    p = subprocess.run([*CLI, "check", str(bad)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "waypoints_z" in p.stderr and len(p.stderr.strip().splitlines()) == 1
    p = subprocess.run([*CLI, "check", "comparison"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and re.search(r"valid, nothing started \(\d+ run\(s\): ", p.stderr), p.stderr
