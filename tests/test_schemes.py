"""Schemes as data: found by name or file, their display block checked, a run's scheme told from its
configuration (every law and link it does not name at the defaults'), and the mistakes a user makes
with scheme files refused in one line."""

import subprocess
import sys

import pytest
from conftest import ROOT

from usvuav_msgs_py.params import ConfigError, load_config
from usvuav_msgs_py.schemes import CUSTOM, display, load_scheme, scheme_file, scheme_of
from usvuav_sim.campaign import spec


def cfg_of(scheme=None, scenario="mission", **overrides):
    return load_config(scenario, overrides or None, [scheme_file(scheme)] if scheme else ())


@pytest.mark.parametrize(
    "name",
    [
        "proposed",
        "static_trigger",
        "adaptive_fuzzy",
        "los_pid",
        "los_pid_hysteresis",
        "fuzzy_uniform",
        "fuzzy_logarithmic",
    ],
)
def test_each_shipped_scheme_is_what_its_configuration_is(name):
    assert scheme_of(cfg_of(name, "comparison")) == name
    d = display(name)
    assert d.title and d.short and d.color and d.line[1] > 0
    assert (d.paper == name) == (name in ("proposed", "static_trigger", "adaptive_fuzzy"))


def test_a_law_or_link_no_scheme_names_makes_a_custom_run():
    assert scheme_of(cfg_of()) == "proposed"  # the mission at the defaults
    assert scheme_of(cfg_of(uav_controller={"law": "cascaded_pid"})) == CUSTOM  # the drone flies another law
    assert scheme_of(cfg_of(quantizer_channel={"f_f.mode": "uniform"})) == CUSTOM
    # without the drone, its law and links are not part of the run
    assert scheme_of(cfg_of(scenario="comparison", uav_controller={"law": "cascaded_pid"})) == "proposed"
    # a gain is not a scheme: a campaign's grid point of the proposed scheme is still the proposed scheme
    assert scheme_of(cfg_of(usv_controller={"adaptation": "off"})) == "proposed"


def test_a_scheme_file_that_shadows_a_known_scheme_is_refused(tmp_path):
    f = tmp_path / "proposed.yaml"
    f.write_text(scheme_file("los_pid").read_text())
    with pytest.raises(
        ConfigError,
        match=r"proposed\.yaml: a scheme file named 'proposed' shadows the scheme "
        r"'proposed'",
    ):
        load_scheme(str(f))


def test_a_scheme_file_by_path_keeps_its_display(tmp_path):
    f = tmp_path / "my_pid.yaml"
    f.write_text(scheme_file("los_pid").read_text().replace('title: "LOS-PID, continuous"', 'title: "my PID"'))
    assert load_scheme(str(f)).title == "my PID" and display("my_pid").title == "my PID"


def test_a_campaign_lists_each_scheme_once(tmp_path):
    (tmp_path / "mine.yaml").write_text(scheme_file("los_pid").read_text())
    camp = tmp_path / "c.yaml"
    camp.write_text("base: ship_short\nschemes: [los_pid, mine.yaml, mine.yaml]\nseeds: [1]\n")
    with pytest.raises(ConfigError, match=r"schemes: 'mine' twice"):
        spec.load_campaign(camp)


def test_a_bad_colour_stops_the_run_before_it_starts(tmp_path):
    f = tmp_path / "pinkish.yaml"
    f.write_text(scheme_file("los_pid").read_text().replace("color: tab:purple", "color: tab:pinkk"))
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "usvuav_sim.run.launcher",
            "--scenario",
            "ship_short",
            "--schemes",
            str(f),
            "--quiet",
            "--out",
            str(tmp_path / "out"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert "pinkish.yaml: scheme.color = 'tab:pinkk' is not a matplotlib colour" in p.stderr


@pytest.mark.parametrize(
    "block,words",
    [
        ("scheme: {shrt: x}\n", "unknown key scheme.shrt (did you mean `short`?)"),
        ("scheme: {paper: ours}\n", "scheme.paper = 'ours' must be one of proposed, static_trigger, adaptive_fuzzy"),
        ("scheme: {line: ['~', 1]}\n", "scheme.line = ['~', 1] must be [style, width]"),
        ("scheme: {}\nusv_controller:\n  ros__parameters:\n    law: nope\n", "usv_controller.law = 'nope'"),
    ],
)
def test_a_bad_scheme_file_names_the_key(tmp_path, block, words):
    f = tmp_path / "bad_one.yaml"
    f.write_text(block)
    with pytest.raises(ConfigError) as e:
        load_config("ship_short", extra_files=[load_scheme(str(f)).path])
    assert words in str(e.value) and str(f) in str(e.value)
