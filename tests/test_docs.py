"""The guide cannot rot: its generated pages are what their commands write now, MkDocs builds it
with every link and anchor found (--strict), and the README stays a page for users."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, free_domain_id, write_tiny_campaign

from usvuav_sim.analysis.tables import fmt
from usvuav_sim.docs import parameters

BIN = Path(sys.executable).parent


def test_the_parameter_reference_is_what_the_schema_writes():
    page = (ROOT / "docs" / "reference" / "parameters.md").read_text()
    assert page == parameters.page(), (
        "docs/reference/parameters.md is stale: .venv/bin/usvuav-docs parameters docs/reference/parameters.md"
    )


def test_the_reference_names_every_parameter_with_its_range_and_default():
    from usvuav_msgs_py.schema import SCHEMA

    page = parameters.page()
    for node, schema in SCHEMA.items():
        assert f"\n## {node}\n" in page
        for key, spec in schema.items():
            assert f"| `{key}` | {spec.allowed().replace('|', chr(92) + '|')} |" in page, (node, key)
    # a law's own gains, under its own heading, with the equation it belongs to
    assert "### usv_controller: ship controller `adaptive_fuzzy_dsc`" in page
    assert re.search(
        r"\| `k_ue` \| a finite float in \(0, inf\) \| `[\d.]+` \| position-loop gain k_ue of eq \(18\)", page
    )


def test_usvuav_docs_writes_the_page(tmp_path):
    out = tmp_path / "p.md"
    p = subprocess.run([BIN / "usvuav-docs", "parameters", out], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert out.read_text() == parameters.page()


def test_mkdocs_builds_the_guide_strictly(tmp_path):
    p = subprocess.run(
        [BIN / "mkdocs", "build", "--strict", "--site-dir", tmp_path / "site"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
        env={"PATH": "/usr/bin:/bin", "NO_MKDOCS_2_WARNING": "1"},
    )
    assert p.returncode == 0, p.stderr[-3000:]
    assert (tmp_path / "site" / "reference" / "parameters" / "index.html").is_file()
    # the contributing page is CONTRIBUTING.md itself, included
    html = (tmp_path / "site" / "contributing" / "index.html").read_text()
    assert "Tests, in tiers" in html


def test_a_broken_link_fails_the_build(tmp_path):
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "index.md").write_text("# x\n\n[there](nowhere.md) and [here](#no-such-anchor)\n")
    (tmp_path / "mkdocs.yml").write_text(
        (ROOT / "mkdocs.yml").read_text().split("\nnav:")[0].replace("docs_dir: docs", f"docs_dir: {docs}")
    )
    p = subprocess.run(
        [BIN / "mkdocs", "build", "--strict", "-f", tmp_path / "mkdocs.yml", "--site-dir", tmp_path / "site"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
        env={"PATH": "/usr/bin:/bin", "NO_MKDOCS_2_WARNING": "1"},
    )
    assert p.returncode != 0
    assert "nowhere.md" in p.stderr and "no-such-anchor" in p.stderr


def test_the_readme_is_short_and_has_no_diary():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 150
    for word in ("issue", "before:", "session", "was at", "retun"):
        assert word not in text.lower(), word
    # its links all lead to pages that exist
    for target in re.findall(r"\]\(([^)#]+)\)", text):
        if not target.startswith("http"):
            assert (ROOT / target).exists(), target


@pytest.mark.slow
def test_the_results_pages_are_the_outputs_numbers(tmp_path):
    """usvuav-docs results: a run's and a campaign's own numbers on the pages, stamped, with figures."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(62)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    run_dir, camp_dir = tmp_path / "run", tmp_path / "camp"
    for cmd in (
        [ROOT / "scripts" / "run.sh", "--scenario", "ship_short", "--single-process", "--quiet", "--out", run_dir],
        [ROOT / "scripts" / "campaign.sh", write_tiny_campaign(tmp_path), "--out", camp_dir, "--jobs", "2", "--quiet"],
    ):
        p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr[-3000:]
    out = tmp_path / "results"
    p = subprocess.run(
        [BIN / "usvuav-docs", "results", out, "--mission", run_dir, "--campaign", camp_dir],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert p.returncode == 0, p.stderr
    m = json.loads((run_dir / "metrics.json").read_text())
    mission = (out / "mission.md").read_text()
    assert f"| {fmt(m['usv']['mae_z_se_m'])} |" in mission  # the run's own eq (60) index
    assert "![fig5_trajectories](img/mission_fig5_trajectories.png)" in mission
    assert (out / "img" / "mission_fig5_trajectories.png").stat().st_size > 1000
    camp = (out / "camp.md").read_text()
    base = next(
        ln for ln in (camp_dir / "campaign_report.md").read_text().splitlines() if ln.startswith("Base scenario")
    )
    assert base in camp  # its report, whole
    assert re.search(
        r"\*Written on \d{4}-\d\d-\d\d from the code at commit `[0-9a-f]+(\+changes)?` by `usvuav-docs results`", camp
    )
    assert f"<!-- Written by `usvuav-docs results {out} --mission {run_dir} --campaign {camp_dir}`" in camp
    index = (out / "index.md").read_text()
    assert "[The mission, one seed](mission.md)" in index and "(camp.md)" in index
    # a folder that is not a run stops with what to do
    p = subprocess.run([BIN / "usvuav-docs", "results", out, "--mission", tmp_path], capture_output=True, text=True)
    assert p.returncode == 2 and "metrics.json not found: run the run or the campaign first" in p.stderr
