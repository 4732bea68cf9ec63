"""Every command of the guide's tutorials runs in a test. The code blocks (bash and Python) of the
tutorial pages, and the pip-only column of the tools page's "Using it the ROS way" table, line by
line: what no other test runs is run here (on ship_short and a faster rate, where the page's own
run is the long mission), and what another test runs is named here (and that test must exist). A
command added to a tutorial in neither list fails the first test, so a page cannot gain an
untested command."""

import contextlib
import io
import os
import re
import subprocess
import sys

import pytest
from conftest import ROOT, free_domain_id, free_port

DOCS = ROOT / "docs"
TUTORIALS = [
    "index.md",
    "getting-started.md",
    "own-mission.md",
    "schemes.md",
    "extending.md",
    "campaigns.md",
    "live.md",
    "free-run.md",
    "tools.md",
]

# (page, command) -> the test that runs it (with the substitutions it names)
GETTING_STARTED = "test_docs_walkthrough.py::test_getting_started_gives_the_readmes_two_commands_and_they_work"
RUN_ELSEWHERE = {
    **{
        (page, c): GETTING_STARTED
        for page in ("index.md", "getting-started.md")
        for c in ("./scripts/run.sh", "./scripts/test.sh")
    },
    **{
        ("own-mission.md", c): "test_docs_walkthrough.py::test_the_walkthrough_runs_and_writes_what_it_says"
        for c in (
            "./scripts/setup.sh",
            ".venv/bin/usvuav-scenario new",
            "./scripts/run.sh --scenario my_path.yaml --check",
            "./scripts/run.sh --scenario my_path.yaml --out runs/my_path",
            ".venv/bin/usvuav-bag export",
        )
    },
    **{
        ("extending.md", c): "test_outside_package.py::test_an_outside_package_plugs_in_and_out"
        for c in (
            ".venv/bin/python -m pip install -e examples/usvuav_example_law",
            ".venv/bin/python -m pytest examples/usvuav_example_law",
            "./scripts/run.sh --scenario comparison --schemes proposed,example_pd",
            "./scripts/campaign.sh example_pd_heading.yaml",
            "./scripts/campaign.sh example_pd_seeds.yaml",
            "usvuav-report DIR/proposed DIR/example_pd --campaign",
            "python: from usvuav_msgs_py.params import load_config",
        )
    },
    **{
        ("campaigns.md", c): "test_campaign_tls.py::test_the_guides_two_host_section_works_on_this_host"
        for c in (
            "git clone",
            ".venv/bin/usvuav-tls new",
            "ssh beta",
            "TLS=",
            "DASK_CONFIG=config/dask .venv/bin/dask scheduler",
            "DASK_CONFIG=config/dask .venv/bin/dask worker",
            "./scripts/campaign.sh config/campaigns/rho_tradeoff.yaml --scheduler",
            "ssh -N -L",
        )
    },
    ("campaigns.md", "python: import time"): "test_slurm.py::test_campaign_on_slurm_gives_the_local_results",
    (
        "free-run.md",
        "./scripts/run.sh --scenario ship_short --free-run --rate 4",
    ): "test_free_run.py::test_a_paused_plant_engages_the_controllers_failsafe_and_fresh_state_releases_it",
    ("free-run.md", "./scripts/run.sh --free-run --rate 1 --viz"): "test_viz.py::test_a_free_run_watched_live",
    (
        "free-run.md",
        "./scripts/run.sh --scenario my_vessel.yaml --external-plant",
    ): "test_free_run.py::test_an_external_vehicle_on_remapped_topics_closes_the_loop",
    (
        "tools.md",
        ".venv/bin/python -m usvuav_sim.nodes.plant_node",
    ): "test_free_run.py::test_an_external_vehicle_on_remapped_topics_closes_the_loop",
    ("tools.md", ".venv/bin/usvuav-topic list"): "test_ros_tools.py::test_topic_list_shows_topic_and_type",
    ("tools.md", ".venv/bin/usvuav-topic echo"): "test_ros_tools.py::test_topic_echo_once_prints_readable_fields",
    ("tools.md", ".venv/bin/usvuav-topic hz"): "test_ros_tools.py::test_topic_hz_reports_about_the_publisher_rate",
    ("tools.md", ".venv/bin/usvuav-topic info"): "test_ros_tools.py::test_topic_info_verbose_shows_endpoints_and_qos",
}
# (page, command) -> the file a source excerpt (a block with "...") is taken from, line for line
EXCERPTS = {
    ("extending.md", 'python: PREFIX = "example_pd."'): "examples/usvuav_example_law/usvuav_example_law/law.py",
}
# (page, command) -> the test below that runs it
RUN_HERE = {
    ("live.md", "./scripts/run.sh --viz --realtime --rate 5"): "test_the_live_page_serves_a_run_and_its_replay",
    ("live.md", "./scripts/replay.sh runs/<run>/bag --viz --rate 5"): "test_the_live_page_serves_a_run_and_its_replay",
    ("live.md", "python: from usvuav_sim.viz.viewer import Viewer"): "test_the_live_page_serves_a_run_and_its_replay",
    ("extending.md", ".venv/bin/python -c"): "test_the_extending_pages_registry_line_lists_the_shipped_laws",
    ("extending.md", "python: from usvuav_msgs_py.spec import POS"): "test_the_extending_pages_link_runs_as_written",
    ("tools.md", "./scripts/setup.sh"): "(run before every test: scripts/test.sh)",
    **{
        ("tools.md", c): "test_the_tools_pages_bag_and_report_commands"
        for c in (
            ".venv/bin/usvuav-bag info",
            ".venv/bin/usvuav-bag echo",
            ".venv/bin/usvuav-bag export",
            ".venv/bin/usvuav-bag reindex",
            "./scripts/replay.sh",
            ".venv/bin/usvuav-report",
        )
    },
}


def commands(page: str) -> list[str]:
    """Every command line of ``page``'s bash blocks (comments dropped, a trailing ``  #`` comment
    too), each Python block as ``python: <its first line>``, and on the tools page the pip-only
    column of its table."""
    text = (DOCS / page).read_text()
    out = []
    for lang, body in re.findall(r"```(bash|python)\n(.*?)```", text, re.S):
        lines = [ln.split("  #", 1)[0].strip() for ln in body.splitlines()]
        lines = [ln for ln in lines if ln and not ln.startswith("#")]
        out += [f"python: {lines[0]}"] if lang == "python" else lines
    if page == "tools.md":
        table = text[text.index("## Using it the ROS way") :].split("\n## ", 1)[0]
        for row in table.splitlines()[2:]:
            cells = row.split("|")
            if len(cells) > 2:
                out += [c.strip("` ").split("` (")[0] for c in re.findall(r"`[^`]+`", cells[2])[:1]]
    return out


def _key(page: str, cmd: str, table: dict):
    """The entry of ``table`` for ``cmd`` of ``page``: the command itself, or its start up to a word's end."""

    def fits(k: str) -> bool:  # ("TLS=" fits any assignment to TLS)
        return cmd.startswith(k) and (len(cmd) == len(k) or cmd[len(k)] == " " or not k[-1].isalnum())

    return next((k for k in table if k[0] == page and fits(k[1])), None)


def test_every_tutorial_command_is_run_by_a_test():
    seen = set()
    for page in TUTORIALS:
        for cmd in commands(page):
            key = _key(page, cmd, RUN_ELSEWHERE) or _key(page, cmd, RUN_HERE) or _key(page, cmd, EXCERPTS)
            assert key, f"docs/{page}: `{cmd}` is run by no test (tests/test_docs_blocks.py names each one)"
            seen.add(key)
    named = set(RUN_ELSEWHERE) | set(RUN_HERE) | set(EXCERPTS)
    assert seen == named, f"named but gone: {named - seen}"
    for (page, first), source in EXCERPTS.items():
        block = re.search(
            rf"```python\n\s*({re.escape(first[len('python: ') :])}.*?)```", (DOCS / page).read_text(), re.S
        )
        code = re.sub(r"\s", "", (ROOT / source).read_text())  # (as formatted there: whitespace aside)
        for line in block.group(1).splitlines():
            bare = re.sub(r"\s", "", line)
            assert bare in ("", "...") or bare in code, f"docs/{page}: `{line.strip()}` is not in {source}"
    for where in set(RUN_ELSEWHERE.values()):
        file, _, name = where.partition("::")
        body = (ROOT / "tests" / file).read_text()
        assert not name or re.search(rf"^def {name}\(", body, re.M), f"{where}: no such test"
    here = (ROOT / "tests" / "test_docs_blocks.py").read_text()
    for name in set(RUN_HERE.values()) - {"(run before every test: scripts/test.sh)"}:
        assert re.search(rf"^def {name}\(", here, re.M), name


def _env(offset: int) -> dict:
    return dict(os.environ, ROS_DOMAIN_ID=str(free_domain_id(offset)), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")


def _page_command(page: str, start: str) -> str:
    return next(c for c in commands(page) if c.startswith(start))


def _viewer_block(port: int) -> str:
    """live.md's Python block, run as written but for the port (and its output captured)."""
    text = (DOCS / "live.md").read_text()
    block = re.search(r"```python\n(from usvuav_sim\.viz\.viewer import Viewer.*?)```", text, re.S).group(1)
    assert "Viewer(8765" in block
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(block.replace("Viewer(8765", f"Viewer({port}"), "docs/live.md", "exec"), {})
    return out.getvalue()


def _served(cmd: str, port: int, offset: int, tmp_path) -> tuple[subprocess.CompletedProcess, str]:
    """The page's command (ship_short at rate 20 where it runs the mission at 5), the page's viewer
    reading it meanwhile."""
    cmd = cmd.replace("--rate 5", "--rate 20") + f" --viz-port {port} --quiet"
    proc = subprocess.Popen(["bash", "-c", cmd], cwd=ROOT, env=_env(offset), stderr=subprocess.PIPE, text=True)
    try:
        printed = _viewer_block(port)
        _, err = proc.communicate(timeout=180)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return subprocess.CompletedProcess(cmd, proc.returncode, "", err), printed


@pytest.mark.slow
def test_the_live_page_serves_a_run_and_its_replay(tmp_path):
    out = tmp_path / "run"
    run = _page_command("live.md", "./scripts/run.sh --viz")
    p, printed = _served(f"{run} --scenario ship_short --out {out}", free_port(), 56, tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    assert "watch live in Foxglove: open connection ws://127.0.0.1:" in p.stderr
    counts = eval(printed.strip().splitlines()[-1])  # the block prints v.counts
    assert counts.get("/usv/pose", 0) > 10, printed
    replay = _page_command("live.md", "./scripts/replay.sh").replace("runs/<run>/bag", str(out / "bag"))
    p, printed = _served(replay, free_port(), 57, tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    assert eval(printed.strip().splitlines()[-1]).get("/usv/pose", 0) > 10, printed


def test_the_extending_pages_registry_line_lists_the_shipped_laws():
    cmd = _page_command("extending.md", ".venv/bin/python -c")
    p = subprocess.run(
        ["bash", "-c", cmd.replace(".venv/bin/python", sys.executable, 1)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert p.returncode == 0, p.stderr
    assert {"adaptive_fuzzy_dsc", "los_pid"} <= set(eval(p.stdout)), p.stdout


@pytest.mark.slow
def test_the_tools_pages_bag_and_report_commands(tmp_path):
    """The table's bag and report commands on a run of ship_short, as the page gives them (the
    venv's tools by their path; `[...]` options left out, `out/` a temporary folder)."""
    run = tmp_path / "run"
    p = subprocess.run(
        [
            str(ROOT / "scripts" / "run.sh"),
            "--scenario",
            "ship_short",
            "--single-process",
            "--quiet",
            "--out",
            str(run),
        ],
        env=_env(58),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr[-3000:]
    venv_bin = os.path.dirname(sys.executable)
    expect = {
        "usvuav-bag info": "Messages:",
        "usvuav-bag echo": "wrench.torque.z",
        "usvuav-bag export": "rows ->",
        "usvuav-bag reindex": "already whole",
        "replay.sh": "replay: done",
        "usvuav-report": "usvuav-report: report at",
    }
    for cmd in commands("tools.md"):
        tool = next((k for k in expect if k in cmd), None)
        if tool is None:
            continue
        cmd = re.sub(r"\s*\[[^]]*\]", "", cmd).replace("runs/<run>", str(run)).replace("out/", f"{tmp_path}/csv/")
        cmd = cmd.replace(".venv/bin/", venv_bin + "/")
        q = subprocess.run(["bash", "-c", cmd], cwd=ROOT, env=_env(59), capture_output=True, text=True, timeout=300)
        assert q.returncode == 0, f"{cmd}\n{q.stderr[-3000:]}"
        assert expect.pop(tool) in q.stdout + q.stderr, f"{cmd}\n{q.stdout[-2000:]}\n{q.stderr[-2000:]}"
    assert not expect, f"the page no longer gives {sorted(expect)}"
    assert (tmp_path / "csv" / "usv_pose.csv").is_file()


def _block(page: str, lang: str, first: str) -> str:
    text = (DOCS / page).read_text()
    return re.search(rf"```{lang}\n({re.escape(first)}.*?)```", text, re.S).group(1)


def test_the_extending_pages_link_runs_as_written(tmp_path, monkeypatch):
    """The page's send-on-delta link, its entry point and its scheme's channels, as written, in a
    package on the path: ship_short on the cores through it, each channel's delivered value changed
    only by at least its threshold."""
    import numpy as np
    import yaml

    from usvuav_msgs_py import registry
    from usvuav_msgs_py.params import load_config
    from usvuav_sim.run.closed_loop import ClosedLoop

    code = _block("extending.md", "python", "# my_links/send_on_delta.py")
    toml = _block("extending.md", "toml", '[project.entry-points."usvuav.link"]')
    channels = yaml.safe_load(
        _block("extending.md", "yaml", "quantizer_channel:\n  ros__parameters:\n    tau_u: {mode: send_on_delta")
    )
    name, _, target = toml.splitlines()[1].partition(" = ")
    site = tmp_path / "site"
    (site / "my_links").mkdir(parents=True)
    (site / "my_links" / "__init__.py").write_text("")
    (site / "my_links" / "send_on_delta.py").write_text(code)
    info = site / "my_links-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: my_links\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[usvuav.link]\n{name} = {target.strip(chr(34))}\n")
    monkeypatch.syspath_prepend(str(site))
    registry.clear_cache()
    try:
        cfg = load_config("ship_short", {"quantizer_channel": channels["quantizer_channel"]["ros__parameters"]})
        log = ClosedLoop(cfg).run()
    finally:
        monkeypatch.undo()
        registry.clear_cache()
    assert log.finished
    for i, ch in enumerate(("tau_u", "tau_r")):
        threshold = channels["quantizer_channel"]["ros__parameters"][ch]["threshold"]
        sent = np.asarray(log.usv_cmd)[:, i]
        steps = np.abs(np.diff(np.concatenate([[0.0], sent])))
        changes = steps[steps > 0]
        assert len(changes) > 5 and changes.min() >= threshold, (ch, len(changes), changes.min())
