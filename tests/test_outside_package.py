"""An outside package plugs in and out: examples/usvuav_example_law (a ship law and its scheme, found
through entry points) installed by pip, then its own test, a comparison with run.sh and a two-seed
campaign, each in a fresh interpreter (entry points are read when a process first asks), nothing
under src/ or config/ touched; without it, its name is gone and selecting it is refused.

The package is installed from a copy in tmp_path (pip builds a local project in its own folder and
leaves build/ and *.egg-info there) with ``pip install --target`` into a folder of this test's own,
which the test's processes get on PYTHONPATH: entry points are found on sys.path whatever put a
folder there, exactly as in the venv, and the venv the other tests share (several at once, under
pytest-xdist) never sees the law."""

import csv
import importlib.metadata
import json
import math
import os
import shutil
import subprocess
import sys
import textwrap

import pytest
import yaml
from conftest import ROOT, free_domain_id

pytestmark = pytest.mark.slow

EXAMPLE = ROOT / "examples" / "usvuav_example_law"
DIST = "usvuav-example-law"
SCHEME = "example_pd"


def installed(path=None) -> bool:
    importlib.invalidate_caches()
    kw = {"path": [str(path)]} if path else {}
    return any(d.metadata["Name"] == DIST for d in importlib.metadata.distributions(**kw))


SITE: dict = {}  # "path": the --target folder the package is installed into, while it is


def env(offset: int) -> dict:
    """This venv for scripts/*.sh (the package's folder on PYTHONPATH while it is installed), a DDS
    domain of this test's own, discovery on this host only."""
    extra = {"PYTHONPATH": os.pathsep.join(filter(None, [SITE.get("path"), os.environ.get("PYTHONPATH")]))}
    return dict(
        os.environ,
        **(extra if SITE.get("path") else {}),
        USVUAV_VENV=sys.prefix,
        ROS_DOMAIN_ID=str(free_domain_id(offset)),
        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
        PYTHONDONTWRITEBYTECODE="1",
    )


def run(cmd, offset: int, timeout: float, cwd=ROOT) -> subprocess.CompletedProcess:
    p = subprocess.run([str(c) for c in cmd], env=env(offset), cwd=cwd, capture_output=True, text=True, timeout=timeout)
    assert p.returncode == 0, f"{cmd}: exit {p.returncode}\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
    return p


def pip(*args, timeout=180):
    return run([sys.executable, "-m", "pip", *args, "--disable-pip-version-check", "--quiet"], 60, timeout)


def source_tree_status() -> str:
    # --no-optional-locks: a status that never writes the index (another process may be using git)
    return subprocess.run(
        ["git", "--no-optional-locks", "status", "--porcelain", "--", "src", "config"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
        timeout=60,
    ).stdout


def own_test(tmp_path):
    """(a) the example's own test, against the installed package (cwd outside the example)."""
    p = run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", EXAMPLE / "tests"], 61, 300, cwd=tmp_path)
    assert " passed" in p.stdout and "failed" not in p.stdout, p.stdout[-2000:]


def comparison(tmp_path, title: str):
    """(b) run.sh runs the comparison under proposed and the outside scheme, one report."""
    out = tmp_path / "cmp"
    run(
        [
            ROOT / "scripts" / "run.sh",
            "--scenario",
            "comparison",
            "--schemes",
            f"proposed,{SCHEME}",
            "--single-process",
            "--quiet",
            "--out",
            out,
        ],
        62,
        600,
    )
    m = json.loads((out / SCHEME / "metrics.json").read_text())
    assert m["scheme"] == SCHEME and m["laws"]["usv"] == "example_pd" and not m["aborted"]
    assert m["usv"]["path_completed"] is True
    assert m["usv"]["adaptation"] == {}  # diagnostics() gives only "samples": an empty block
    assert m["usv"]["saturated_steps"] == {"tau_u": 0, "tau_r": 0}
    assert title in (out / "report" / "report.md").read_text()


def campaign(tmp_path):
    """(c) a two-seed campaign with the outside scheme beside proposed, cut to 600 steps."""
    camp = tmp_path / "example_pd_seeds.yaml"
    camp.write_text(
        textwrap.dedent(f"""\
        name: example_pd_seeds
        base: comparison
        schemes: [proposed, {SCHEME}]
        set: {{plant.max_steps: 600}}
        seeds: [1, 2]
        wall_limit_s: 120
        """)
    )
    out = tmp_path / "camp"
    run([ROOT / "scripts" / "campaign.sh", camp, "--out", out, "--jobs", "2", "--quiet"], 63, 600)
    with open(out / "results.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["scheme"] == SCHEME]
    assert sorted(int(r["seed"]) for r in rows) == [1, 2]
    for r in rows:
        assert r["aborted"] == "False" and math.isfinite(float(r["mae_z_se_m"])), r


def gone_after_uninstall():
    """(e) a fresh interpreter, the package's folder removed, does not find the law, and selecting it names the known ones."""
    probe = textwrap.dedent("""\
        import json
        from usvuav_msgs_py import registry
        from usvuav_msgs_py.params import ConfigError, load_config
        try:
            load_config(overrides={"usv_controller": {"law": "example_pd"}})
            error = None
        except ConfigError as e:
            error = str(e)
        print(json.dumps({"names": registry.names(registry.SHIP_CONTROLLER), "error": error}))
        """)
    p = run([sys.executable, "-c", probe], 64, 120)
    got = json.loads(p.stdout.strip().splitlines()[-1])
    assert "example_pd" not in got["names"] and got["names"]
    assert got["error"] is not None, "load_config accepted law example_pd without its package"
    assert "usv_controller.law = 'example_pd' is not allowed: must be a registered ship controller" in got["error"]
    assert f"known: {', '.join(got['names'])} (entry-point group usvuav.ship_controller)" in got["error"]


def test_an_outside_package_plugs_in_and_out(tmp_path):
    if installed():
        pytest.skip(f"{DIST} is already installed in {sys.prefix}: the test could not show the law gone without it")
    title = yaml.safe_load((EXAMPLE / "usvuav_example_law" / "example_pd.yaml").read_text())["scheme"]["title"]
    before = source_tree_status()
    copy = tmp_path / "src" / EXAMPLE.name
    shutil.copytree(EXAMPLE, copy, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__", ".pytest_cache"))
    site = tmp_path / "site"
    pip("install", "--no-deps", "--no-build-isolation", "--no-index", "--target", site, copy)
    assert installed(site)
    SITE["path"] = str(site)
    try:
        own_test(tmp_path)
        comparison(tmp_path, title)
        campaign(tmp_path)
        # (e) the package removed, its folder still on the path: the law is gone
        shutil.rmtree(site)
        gone_after_uninstall()
    finally:
        SITE.clear()
    assert not installed()  # the venv the other tests share never had it
    assert source_tree_status() == before  # (d) nothing under src/ or config/ changed
