"""The registry of laws and links (entry points, one group per extension point) and its errors: an
unknown name lists the known ones, a bad gain names the law and the parameter, a plugin that fails to
import says why, each one line and exit code 2 from run.sh's launcher, before anything starts."""

import subprocess
import sys
import textwrap

import pytest
from conftest import ROOT

from usvuav_control import factories
from usvuav_control.interfaces import AircraftController, Link, ShipController
from usvuav_msgs_py import registry
from usvuav_msgs_py.params import ConfigError, known_params, load_config, node_schema
from usvuav_msgs_py.registry import PluginError
from usvuav_sim.campaign import spec


def test_the_built_ins_register_through_the_same_groups():
    assert {"adaptive_fuzzy_dsc", "los_pid"} <= set(registry.names(registry.SHIP_CONTROLLER))
    assert {"adaptive_fuzzy_dsc", "cascaded_pid"} <= set(registry.names(registry.AIRCRAFT_CONTROLLER))
    assert {"hysteresis", "static_trigger", "pass_through", "uniform", "logarithmic"} <= set(
        registry.names(registry.LINK)
    )
    cfg = load_config()
    for law in registry.names(registry.SHIP_CONTROLLER):
        assert isinstance(factories.ship_controller(dict(cfg["usv_controller"], law=law)), ShipController)
    for law in registry.names(registry.AIRCRAFT_CONTROLLER):
        assert isinstance(factories.aircraft_controller(dict(cfg["uav_controller"], law=law)), AircraftController)
    q = cfg["quantizer_channel"]
    for mode in registry.names(registry.LINK):
        assert isinstance(factories.channel_links(dict(q, **{"tau_u.mode": mode}), ("tau_u",))["tau_u"], Link)


def test_each_law_owns_its_parameters():
    c = load_config()["usv_controller"]
    fuzzy, pid = node_schema("usv_controller", c), node_schema("usv_controller", dict(c, law="los_pid"))
    assert "k_ue" in fuzzy and "los_pid.k_s" not in fuzzy
    assert "los_pid.k_s" in pid and "k_ue" not in pid
    assert {"delta", "tau_u_max", "law"} <= set(fuzzy) & set(pid)  # the node's own
    assert {"k_ue", "los_pid.k_s"} <= set(known_params("usv_controller"))


def test_unknown_names_get_the_known_ones():
    with pytest.raises(
        PluginError,
        match=r"usv_controller\.law = 'los_pd' is not allowed: must be a registered "
        r"ship controller \(did you mean `los_pid`\?\); known: adaptive_fuzzy_dsc, "
        r"(.*, )?los_pid",
    ):
        load_config(overrides={"usv_controller": {"law": "los_pd"}})
    with pytest.raises(
        ConfigError, match=r"unknown parameter usv_controller\.k_uee \(did you mean `k_ue` or `k_u`\?\)"
    ):
        load_config(overrides={"usv_controller": {"k_uee": 0.3}})
    with pytest.raises(ConfigError, match=r"quantizer_channel\.tau_r\.mode = 'uniforms' .*did you mean `uniform`"):
        load_config(overrides={"quantizer_channel": {"tau_r.mode": "uniforms"}})


def test_a_campaign_sweeps_the_law(tmp_path):
    camp = tmp_path / "laws.yaml"
    camp.write_text("base: ship_short\ngrid:\n  usv_controller.law: [adaptive_fuzzy_dsc, los_pid]\nseeds: [1]\n")
    c = spec.load_campaign(camp)
    runs = spec.expand(c)
    assert [spec.config_of(c, r)["usv_controller"]["law"] for r in runs] == ["adaptive_fuzzy_dsc", "los_pid"]
    camp.write_text("base: ship_short\ngrid:\n  usv_controller.law: [adaptive_fuzzy_dsc, nope]\nseeds: [1]\n")
    with pytest.raises(ConfigError, match=r"usv_controller\.law = 'nope' is not allowed: must be a registered"):
        spec.load_campaign(camp)


def fake_distribution(site, dist: str, group: str, entry: str, code: str | None = None, module: str = ""):
    """A distribution as pip would leave it on ``site``: its dist-info with one entry point ``entry`` of
    ``group``, and (``code``) the package ``module`` it names."""
    if code is not None:
        (site / module).mkdir(parents=True)
        (site / module / "__init__.py").write_text(textwrap.dedent(code))
    info = site / f"{dist}-0.1.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[{group}]\n{entry}\n")


def _launch(tmp_path, scenario_text, extra_path=None):
    scen = tmp_path / "scen.yaml"
    scen.write_text(textwrap.dedent(scenario_text))
    env = None
    if extra_path is not None:
        import os

        env = dict(os.environ, PYTHONPATH=str(extra_path))
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "usvuav_sim.run.launcher",
            "--scenario",
            str(scen),
            "--quiet",
            "--out",
            str(tmp_path / "out"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        cwd=ROOT,
    )


def test_run_stops_before_anything_starts_on_an_unknown_law(tmp_path):
    p = _launch(
        tmp_path,
        """\
        usv_controller:
          ros__parameters:
            law: los_pd
        """,
    )
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr
    assert (
        "scen.yaml: usv_controller.law = 'los_pd' is not allowed" in lines[0]
        and "known: adaptive_fuzzy_dsc" in lines[0]
    )
    assert not (tmp_path / "out").exists()


def test_run_stops_on_a_bad_gain_of_the_selected_law(tmp_path):
    p = _launch(
        tmp_path,
        """\
        usv_controller:
          ros__parameters:
            law: los_pid
            los_pid:
              heading_zeta: -2.0
        """,
    )
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1
    assert "usv_controller.los_pid.heading_zeta = -2.0 is not allowed: must be a finite float in (0, inf)" in p.stderr


def test_a_plugin_that_fails_to_import_says_why(tmp_path):
    """An installed distribution whose entry point names a module that is not there (its dist-info on
    the path, as pip would leave it): the run that selects it stops with the import's error; the
    other runs do not notice it."""
    site = tmp_path / "site"
    fake_distribution(site, "broken_law", "usvuav.ship_controller", "broken = no_such_module_xyz.law:Law")
    p = _launch(
        tmp_path,
        """\
        usv_controller:
          ros__parameters:
            law: broken
        """,
        extra_path=site,
    )
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert (
        "usv_controller.law = 'broken' is not allowed: its plugin (no_such_module_xyz.law:Law, entry-point group "
        "usvuav.ship_controller) failed to import: ModuleNotFoundError: No module named 'no_such_module_xyz'"
        in p.stderr
    )
    ok = subprocess.run(
        [
            sys.executable,
            "-c",
            "from usvuav_msgs_py.params import load_config; print(load_config()['usv_controller']['law'])",
        ],
        capture_output=True,
        text=True,
        timeout=60,
        env=dict(__import__("os").environ, PYTHONPATH=str(site)),
    )
    assert ok.returncode == 0 and ok.stdout.strip() == "adaptive_fuzzy_dsc", ok.stderr


def test_a_package_installed_in_a_running_process_is_found_after_clear_cache(tmp_path, monkeypatch):
    """A law made visible mid-process (its dist-info on sys.path, as pip would leave it): after
    ``registry.clear_cache`` the registry, the known parameters and the schemes all see it."""
    site = tmp_path / "site"
    fake_distribution(
        site,
        "tiny_law",
        "usvuav.ship_controller",
        "tiny = tiny_law:TinyLaw",
        '''\
        from usvuav_control.laws.ship_los_pid import LosPidShipController
        from usvuav_msgs_py.spec import POS

        class TinyLaw(LosPidShipController):
            PARAMS = {**LosPidShipController.PARAMS, "tiny.gain": POS("a gain of its own", default=1.0)}
        ''',
        "tiny_law",
    )
    load_config()  # the caches filled without it
    monkeypatch.syspath_prepend(str(site))
    registry.clear_cache()
    try:
        cfg = load_config(overrides={"usv_controller": {"law": "tiny", "tiny.gain": 2.0}})
        assert cfg["usv_controller"]["tiny.gain"] == 2.0 and "tiny.gain" in known_params("usv_controller")
    finally:
        monkeypatch.undo()
        registry.clear_cache()
    assert "tiny" not in registry.names(registry.SHIP_CONTROLLER)
    with pytest.raises(ConfigError, match="unknown parameter usv_controller.tiny.gain"):
        load_config(overrides={"usv_controller": {"tiny.gain": 2.0}})


@pytest.mark.parametrize(
    "body,words",
    [
        ("usv_controller:\n  ros__parameters: 5\n", "usv_controller.ros__parameters must be a mapping"),
        ("usv_controller:\n  ros__parameters: [1, 2]\n", "usv_controller.ros__parameters must be a mapping"),
    ],
)
def test_a_node_block_that_is_not_a_mapping_is_refused(tmp_path, body, words):
    f = tmp_path / "s.yaml"
    f.write_text(body)
    with pytest.raises(ConfigError, match=words):
        load_config(str(f))
    with pytest.raises(ConfigError, match="usv_controller must be a mapping"):
        load_config(overrides={"usv_controller": 5})


def test_nodes_declare_and_run_the_law_and_link_their_parameters_select(ros_context):
    """A node given another law or link than the defaults' (as --params-file or parameter_overrides
    would): it declares that implementation's parameters, with the values given, and builds it."""
    from conftest import overrides

    from usvuav_control.laws.ship_los_pid import LosPidShipController
    from usvuav_control.links.uniform import UniformQuantizer
    from usvuav_control.nodes.quantizer_channel_node import QuantizerChannelNode
    from usvuav_control.nodes.usv_controller_node import UsvControllerNode

    ctl = UsvControllerNode(context=ros_context, parameter_overrides=overrides({"law": "los_pid", "los_pid.k_s": 0.55}))
    link = QuantizerChannelNode(
        context=ros_context, parameter_overrides=overrides({"tau_u.mode": "uniform", "tau_u.step": 1234.0})
    )
    try:
        assert isinstance(ctl.controller, LosPidShipController) and ctl.controller.p["k_s"] == 0.55
        assert ctl.has_parameter("los_pid.k_s") and not ctl.has_parameter("k_ue")  # only the selected law's
        assert isinstance(link.links["tau_u"], UniformQuantizer) and link.links["tau_u"].step == 1234.0
    finally:
        ctl.destroy_node()
        link.destroy_node()


def test_a_non_selected_parameter_is_accepted_when_any_declaring_implementation_accepts_it(tmp_path, monkeypatch):
    """Two links declaring rho with other ranges: a value one of them accepts is not refused by the other
    while neither is selected (the defaults' rho = 0.94 with a narrower link installed)."""
    site = tmp_path / "site"
    fake_distribution(
        site,
        "narrow_link",
        "usvuav.link",
        "aaa_narrow = narrow_link:Narrow",
        '''\
        from usvuav_control.links.pass_through import PassThrough
        from usvuav_msgs_py.spec import Spec

        class Narrow(PassThrough):
            PARAMS = {"rho": Spec("float", "a density of its own", 0.95, 1.0, False, True)}
        ''',
        "narrow_link",
    )
    monkeypatch.syspath_prepend(str(site))
    registry.clear_cache()
    try:
        from usvuav_msgs_py.schemes import scheme_file

        cfg = load_config("comparison", extra_files=[scheme_file("static_trigger")])
        assert cfg["quantizer_channel"]["tau_u.rho"] == 0.94
        with pytest.raises(
            ConfigError,
            match=r"tau_u\.rho = 1\.5 is not allowed: .*declared by .*aaa_narrow.*"
            r"hysteresis.*none accepts it",
        ):
            load_config(overrides={"quantizer_channel": {"tau_u.mode": "static_trigger", "tau_u.rho": 1.5}})
        with pytest.raises(ConfigError, match=r"tau_u\.rho = 0\.9 is not allowed: must be a finite float in \[0\.95"):
            load_config(overrides={"quantizer_channel": {"tau_u.mode": "aaa_narrow", "tau_u.rho": 0.9}})
    finally:
        monkeypatch.undo()
        registry.clear_cache()


def test_a_plugins_default_is_validated_and_not_shared(tmp_path, monkeypatch):
    site = tmp_path / "site"
    fake_distribution(
        site,
        "bad_default",
        "usvuav.ship_controller",
        "bd = bad_default:Law",
        '''\
        from usvuav_control.laws.ship_los_pid import LosPidShipController
        from usvuav_msgs_py.spec import POS, A

        class Law(LosPidShipController):
            PARAMS = {**LosPidShipController.PARAMS, "bd.gain": POS("a gain", default=-3.0),
                      "bd.list": A("a list", 2, default=[1.0, 2.0])}
        ''',
        "bad_default",
    )
    monkeypatch.syspath_prepend(str(site))
    registry.clear_cache()
    try:
        with pytest.raises(
            ConfigError,
            match=r"\(the default of bd\.gain\): usv_controller\.bd\.gain = -3\.0 is not "
            r"allowed",
        ):
            load_config(overrides={"usv_controller": {"law": "bd"}})
        cfg = load_config(overrides={"usv_controller": {"law": "bd", "bd.gain": 1.0}})
        cfg["usv_controller"]["bd.list"].append(99.0)
        again = load_config(overrides={"usv_controller": {"law": "bd", "bd.gain": 1.0}})
        assert again["usv_controller"]["bd.list"] == [1.0, 2.0]
    finally:
        monkeypatch.undo()
        registry.clear_cache()
