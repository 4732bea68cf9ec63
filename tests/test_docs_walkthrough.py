"""The guide's tutorials, copied command by command: "Your own path and mission" (docs/own-mission.md;
only the scenario file and the run folder moved into a temporary folder) works from the repository
root and the numbers the page gives for that run are the run's (same seed, same run); "Getting
started" (docs/getting-started.md) gives the README's two commands, and they work (on ship_short and
the quick tier's smallest module, where the page's own run and suite are long)."""

import json
import os
import re
import subprocess

import pytest
import yaml
from conftest import ROOT, free_domain_id

pytestmark = pytest.mark.slow


def _section():
    return (ROOT / "docs" / "own-mission.md").read_text()


def _commands(text):
    """The first bash block of ``text``: its commands, comments (whole lines and trailing) dropped."""
    block = re.search(r"```bash\n(.*?)```", text, re.S).group(1)
    return [
        ln.split("  #", 1)[0].strip() for ln in block.splitlines() if ln.strip() and not ln.lstrip().startswith("#")
    ]


def _num(pattern, text):
    m = re.search(pattern, text)
    assert m, f"docs/own-mission.md no longer says {pattern!r}"
    return [float(v) for v in m.groups()]


@pytest.fixture(scope="module")
def walked(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("walk")
    env = dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(60)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    for cmd in _commands(_section()):
        cmd = cmd.replace("my_path.yaml", str(tmp / "my_path.yaml")).replace("runs/my_path", str(tmp / "runs/my_path"))
        p = subprocess.run(["bash", "-c", cmd], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, f"{cmd}\n{p.stderr[-3000:]}"
    return tmp


def test_the_walkthrough_runs_and_writes_what_it_says(walked):
    run = walked / "runs" / "my_path"
    for f in (
        "metrics.json",
        "report/report.md",
        "report/fig5_trajectories.png",
        "csv/usv_pose.csv",
        "csv/uav_pose.csv",
        "bag/metadata.yaml",
    ):
        assert (run / f).is_file(), f
    m = json.loads((run / "metrics.json").read_text())
    assert not m["aborted"] and m["usv"]["path_completed"]
    assert len((run / "csv" / "usv_pose.csv").read_text().splitlines()) == m["steps"] + 1


def test_the_pages_numbers_are_the_runs(walked):
    s = _section()
    m = json.loads((walked / "runs" / "my_path" / "metrics.json").read_text())
    u, a = m["usv"], m["uav"]
    steps, sim = _num(r"The run: (\d+) steps, ([\d.]+) s of sim time", s)
    assert (steps, sim) == (m["steps"], round(m["sim_time_s"], 1))
    times = [float(v) for v in re.search(r"passes W1, W2, W3 at ([\d., ]+) s", s).group(1).split(", ")]
    assert times == [round(t, 1) for t in u["waypoints_passed_s"]]
    z, psi = _num(r"MAE z_se ([\d.]+) m, psi_e ([\d.]+)°", s)
    assert (z, psi) == (round(u["mae_z_se_m"], 2), round(u["mae_psi_e_deg"], 2))
    sep, sur, back, dist = _num(
        r"separates\s+at ([\d.]+) s, surveys from ([\d.]+) s, is back at ([\d.]+) s, "
        r"([\d.]+) m from",
        s,
    )
    ph = a["phase_times_s"]
    assert (sep, sur, back) == (round(ph["separate"], 1), round(ph["survey"], 1), round(ph["rendezvous"], 1))
    assert dist == round(a["rendezvous_distance_m"], 2)
    x, y, zz, tilt = _num(r"MAE x / y /\s+z ([\d.]+) / ([\d.]+) / ([\d.]+) m, tilt at most ([\d.]+)°", s)
    assert (x, y, zz, tilt) == (
        round(a["mae_x_ae_m"], 2),
        round(a["mae_y_ae_m"], 2),
        round(a["mae_z_ae_m"], 2),
        round(a["max_tilt_deg"], 1),
    )
    w = yaml.safe_load((walked / "my_path.yaml").read_text())["guidance"]["ros__parameters"]["uav"]
    got = _num(r"W_start ([\d.]+) m, W_end ([\d.]+) m, L_a ([\d.]+) m, W_set ([\d.]+) m", s)
    assert got == [w["w_start_s_m"], w["w_end_s_m"], w["l_a_m"], w["w_set_m"]]


def _block(path):
    return _commands((ROOT / path).read_text())


def test_getting_started_gives_the_readmes_two_commands_and_they_work(tmp_path):
    cmds = _block("docs/getting-started.md")
    assert cmds == _block("README.md") == _block("docs/index.md") == ["./scripts/run.sh", "./scripts/test.sh"]
    env = dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(61)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    short = {
        "./scripts/run.sh": f"./scripts/run.sh --scenario ship_short --quiet --out {tmp_path / 'run'}",
        "./scripts/test.sh": "USVUAV_TEST_WORKERS=0 ./scripts/test.sh --quick -q -p no:cacheprovider tests/test_cdr.py",
    }
    for cmd in cmds:
        p = subprocess.run(["bash", "-c", short[cmd]], cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, f"{short[cmd]}\n{p.stdout[-2000:]}\n{p.stderr[-3000:]}"
    m = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert not m["aborted"] and m["usv"]["path_completed"]
    assert " passed" in p.stdout
