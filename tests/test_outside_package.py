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
import re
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


def _page_block(lang: str, first: str) -> str:
    """A block of docs/extending.md, the page these steps follow."""
    text = (ROOT / "docs" / "extending.md").read_text()
    return re.search(rf"```{lang}\n([ ]*{re.escape(first)}.*?)```", text, re.S).group(1)


def campaign(tmp_path):
    """(c) the page's campaign (example_pd_heading.yaml: the outside scheme's grid beside proposed),
    cut to two seeds of 600 steps; then the page's seeds campaign (example_pd_seeds.yaml, cut the
    same way) and its report of the comparison with Table 1's intervals."""
    spec = yaml.safe_load(_page_block("yaml", "# example_pd_heading.yaml"))
    spec.update(seeds=[1, 2], set={"plant.max_steps": 600}, wall_limit_s=120)
    camp = tmp_path / "example_pd_heading.yaml"
    camp.write_text(yaml.safe_dump(spec))
    out = tmp_path / "camp"
    run([ROOT / "scripts" / "campaign.sh", camp, "--out", out, "--jobs", "2", "--quiet"], 63, 600)
    with open(out / "results.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["scheme"] == SCHEME]
    assert sorted(int(r["seed"]) for r in rows) == [1, 1, 1, 2, 2, 2]  # the three k_heading values
    for r in rows:
        assert r["aborted"] == "False" and math.isfinite(float(r["mae_z_se_m"])), r
    # the page's seeds campaign (cut the same way), and the comparison's report with its intervals
    seeds = yaml.safe_load(_page_block("yaml", "# example_pd_seeds.yaml"))
    seeds.update(seeds=[1, 2], set={"plant.max_steps": 600}, wall_limit_s=120)
    (tmp_path / "example_pd_seeds.yaml").write_text(yaml.safe_dump(seeds))
    block = _page_block("bash", "./scripts/campaign.sh example_pd_seeds.yaml").splitlines()
    cmp, out_seeds = tmp_path / "cmp", tmp_path / "camp_seeds"
    for cmd in (ln.split("  #")[0].strip() for ln in block if ln.strip() and not ln.startswith("#")):
        cmd = cmd.replace("example_pd_seeds.yaml", f"{tmp_path / 'example_pd_seeds.yaml'} --out {out_seeds} --quiet")
        cmd = cmd.replace("DIR/", f"{cmp}/").replace("runs/campaigns/example_pd_seeds", str(out_seeds))
        cmd = cmd.replace("./scripts/", f"{ROOT / 'scripts'}/")
        p = run(["bash", "-c", f"PATH={os.path.dirname(sys.executable)}:$PATH {cmd}"], 65, 600)
    table = (cmp / "comparison_report" / "report.md").read_text()
    assert "mean ± hw (95 % t, 2 seeds)" in table and "campaign `example_pd_seeds`" in table, p.stderr[-2000:]


def the_pages_closed_loop():
    """(f) the page's closed loop on the cores, as written, with the package on the path."""
    code = _page_block("python", "from usvuav_msgs_py.params import load_config")
    p = run([sys.executable, "-c", textwrap.dedent(code) + "\nprint(len(log.ship), log.finished)\n"], 66, 300)
    steps, finished = p.stdout.split()[-2:]
    assert int(steps) > 1000 and finished == "True", p.stdout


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
        the_pages_closed_loop()
        # (e) the package removed, its folder still on the path: the law is gone
        shutil.rmtree(site)
        gone_after_uninstall()
    finally:
        SITE.clear()
    assert not installed()  # the venv the other tests share never had it
    assert source_tree_status() == before  # (d) nothing under src/ or config/ changed
