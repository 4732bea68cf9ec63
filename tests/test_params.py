"""Tests of the parameter schema, config loading (defaults + scenario + overrides) and validation."""

import math
from pathlib import Path

import pytest
import yaml

from usvuav_control.laws.ship_fuzzy_dsc import FuzzyDscShipParams
from usvuav_msgs_py.params import SCHEMA, ConfigError, config_dir, known_params, load_config, node_schema, validate_node

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def source_tree_config(monkeypatch):
    monkeypatch.setenv("USVUAV_CONFIG_DIR", str(ROOT / "config"))


def write_scenario(tmp_path, body: dict, name="scenario.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(body))
    return path


def node_file(node, params):
    return {node: {"ros__parameters": params}}


# --- the defaults -----------------------------------------------------------------


def test_defaults_validate():
    cfg = load_config()
    assert set(cfg) == set(SCHEMA)
    for node in SCHEMA:
        # the node's own parameters and its selected law's or links' are there; the rest are those of
        # other registered implementations (the gains of the laws another scheme selects)
        schema = node_schema(node, cfg[node])
        assert set(schema) <= set(cfg[node]) <= set(known_params(node)), node
        for key, spec in schema.items():
            v = cfg[node][key]
            if spec.kind == "float":
                assert isinstance(v, float) and math.isfinite(v), (node, key)
            elif spec.kind == "int":
                assert isinstance(v, int) and not isinstance(v, bool), (node, key)
            elif spec.kind == "float_array":
                assert len(v) >= spec.min_len and all(isinstance(x, float) for x in v), (node, key)
    c = cfg["usv_controller"]
    assert c["k_u"] == 130.0 and c["k_r"] == 6.0e5  # eq (58)
    assert 0.0 < cfg["quantizer_channel"]["tau_u.rho"] < 1.0
    assert cfg["plant"]["control_period_s"] == cfg["usv_controller"]["control_period_s"] == 0.1  # shared
    FuzzyDscShipParams.from_config(c)  # everything the controller needs is there


@pytest.mark.parametrize("scenario", sorted(p.name for p in (ROOT / "config" / "scenarios").glob("*.yaml")))
def test_shipped_scenarios_validate(scenario):
    by_path = load_config(scenario=str(ROOT / "config" / "scenarios" / scenario))
    assert load_config(scenario=Path(scenario).stem) == by_path
    assert set(by_path) == set(SCHEMA)


def test_config_dir_from_environment():
    assert config_dir() == ROOT / "config"


# --- bad values: ConfigError naming the parameter and what it must be ------------------

BAD_VALUES = [
    ("usv_controller", "k_u", -1.0, "(0, inf)"),
    ("usv_controller", "k_u", 0.0, "(0, inf)"),
    ("quantizer_channel", "tau_u.rho", 1.0, "(0, 1)"),
    ("quantizer_channel", "tau_u.rho", 0.0, "(0, 1)"),
    ("quantizer_channel", "tau_r.u_min", -3.0, "(0, inf)"),
    ("guidance", "usv.waypoints_x", [0.0], "at least 2"),
    ("usv_controller", "k_ue", math.nan, "not finite"),
    ("usv_controller", "k_ue", math.inf, "not finite"),
    ("usv_controller", "k_ue", -math.inf, "not finite"),
    ("usv_controller", "k_ue", "abc", "not a number"),
    ("usv_controller", "k_ue", True, "not a number"),
    ("guidance", "usv.u_d", [4.0], "not a number"),
    ("usv_controller", "fls_u_centres", [0.0, math.nan], "not finite"),
    ("quantizer_channel", "tau_u.mode", "log", "must be a registered link"),
    ("usv_controller", "cos_min", 0.0, "(0, 1]"),
]


@pytest.mark.parametrize("node,key,value,allowed", BAD_VALUES)
def test_bad_value_in_overrides(node, key, value, allowed):
    with pytest.raises(ConfigError) as err:
        load_config(overrides={node: {key: value}})
    msg = str(err.value)
    assert f"{node}.{key}" in msg and "must" in msg and allowed in msg, msg
    assert msg.startswith("overrides:")


def _nest(key, value):
    """`tau_u.rho` -> {"tau_u": {"rho": value}} as a params file writes it."""
    head, *rest = key.split(".")
    return {head: _nest(".".join(rest), value)} if rest else {key: value}


@pytest.mark.parametrize("node,key,value,allowed", BAD_VALUES)
def test_bad_value_in_scenario_file(tmp_path, node, key, value, allowed):
    path = write_scenario(tmp_path, node_file(node, _nest(key, value)))
    with pytest.raises(ConfigError) as err:
        load_config(scenario=str(path))
    msg = str(err.value)
    assert f"{node}.{key}" in msg and "must" in msg and allowed in msg, msg
    assert str(path) in msg  # the message names the file


def test_one_waypoint_in_both_lists(tmp_path):
    path = write_scenario(tmp_path, node_file("guidance", {"usv": {"waypoints_x": [0.0], "waypoints_y": [1.0]}}))
    with pytest.raises(ConfigError, match=r"guidance\.usv\.waypoints_x .*must be a list of at least 2"):
        load_config(scenario=str(path))


def test_yaml_nan_and_inf_are_rejected(tmp_path):
    for text in (".nan", ".inf", "-.inf"):
        path = tmp_path / "s.yaml"
        path.write_text(f"usv_controller:\n  ros__parameters:\n    k_ue: {text}\n")
        with pytest.raises(ConfigError, match=r"usv_controller\.k_ue .*not finite.*must"):
            load_config(scenario=str(path))


def test_integer_parameter_must_be_integral():
    with pytest.raises(ConfigError, match=r"seed .*not an integer.*must be a finite int"):
        load_config(overrides={"plant": {"seed": 1.5}})
    assert load_config(overrides={"plant": {"max_steps": 10.0}})["plant"]["max_steps"] == 10


@pytest.mark.parametrize(
    "override,words",
    [
        ({"usv_controller": {"gamma_range_u": [2.0, 3.0]}}, "gamma_range_u = [2.0, 3.0] must be two multiples"),
        ({"usv_controller": {"lambda0_r": 200.0}}, "lambda0_r must not exceed lambda_max_r"),
        ({"plant": {"internal_step_s": 0.5}}, "internal_step_s must not exceed control_period_s"),
        (
            {"usv_controller": {"delta": 8.0}},
            "guidance.usv.start_ahead_m = 6 is not allowed: must be at least usv_controller.delta = 8",
        ),
        ({"guidance": {"usv.waypoints_x": [0.0, 1.0, 2.0]}}, "must have the same length"),
        (
            {"guidance": {"usv.waypoints_x": [0.0, 0.0, 1.0], "usv.waypoints_y": [0.0, 0.0, 1.0]}},
            "consecutive waypoints must differ",
        ),
        (
            {"guidance": {"usv.mode": "yaw_rate_profile", "usv.profile_t_end": [30.0, 20.0, 170.0]}},
            "must be increasing",
        ),
    ],
)
def test_cross_checks(override, words):
    with pytest.raises(ConfigError) as err:
        load_config(overrides=override)
    assert words in str(err.value)


# --- file structure errors ----------------------------------------------------------


def test_unknown_key_in_scenario_file(tmp_path):
    path = write_scenario(tmp_path, node_file("usv_controller", {"k_foo": 1.0}))
    with pytest.raises(ConfigError) as err:
        load_config(scenario=str(path))
    msg = str(err.value)
    assert "unknown parameter usv_controller.k_foo" in msg and str(path) in msg


def test_unknown_nested_key_in_scenario_file(tmp_path):
    path = write_scenario(tmp_path, node_file("quantizer_channel", {"tau_u": {"rho": 0.8, "rhoo": 0.8}}))
    with pytest.raises(ConfigError, match=r"unknown parameter quantizer_channel\.tau_u\.rhoo"):
        load_config(scenario=str(path))


def test_unknown_shared_key_in_scenario_file(tmp_path):
    path = write_scenario(tmp_path, {"/**": {"ros__parameters": {"control_period": 0.1}}})
    with pytest.raises(ConfigError, match=r"unknown shared parameter /\*\*\.control_period"):
        load_config(scenario=str(path))


def test_unknown_node_in_scenario_file(tmp_path):
    path = write_scenario(tmp_path, node_file("usv_controler", {"k_u": 1.0}))
    with pytest.raises(ConfigError) as err:
        load_config(scenario=str(path))
    msg = str(err.value)
    assert "unknown node 'usv_controler'" in msg and "usv_controller" in msg.split("known:")[1]


def test_unknown_node_in_validate_node():
    with pytest.raises(ConfigError, match=r"unknown node 'nope' \(known: plant"):
        validate_node("nope", {})


def test_missing_parameter_is_named():
    params = dict(load_config()["usv_controller"])
    del params["k_re"]
    with pytest.raises(ConfigError, match=r"missing parameter usv_controller\.k_re"):
        validate_node("usv_controller", params)


def test_missing_scenario_file(tmp_path):
    missing = tmp_path / "nope.yaml"
    with pytest.raises(ConfigError, match="not found") as err:
        load_config(scenario=str(missing))
    assert str(missing) in str(err.value)
    with pytest.raises(ConfigError, match=r"scenario file not found: .*scenarios/no_such_scenario\.yaml"):
        load_config(scenario="no_such_scenario")


@pytest.mark.parametrize(
    "text,words",
    [
        ("usv_controller: [1, 2\n", "not valid YAML"),
        ("- 1\n- 2\n", "top level must be a mapping"),
        ("usv_controller:\n  k_u: 1.0\n", "must hold exactly one key, ros__parameters"),
    ],
)
def test_malformed_scenario_file(tmp_path, text, words):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=words):
        load_config(scenario=str(path))


@pytest.mark.parametrize(
    "text,words",
    [
        ("usv_controller:\n\t- 1\n", r"line 2, column 1: found character '\\t' that cannot start any token"),
        ("usv_controller: *x\n", r"line 1, column 17: found undefined alias 'x'"),
    ],
)
def test_a_refused_file_is_explained_by_pyyamls_own_parser(tmp_path, text, words):
    """The fast parser (libyaml) reads the files; where it refuses one, the message is PyYAML's, which
    names the character and the alias, at the same line and column."""
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=words):
        load_config(scenario=str(path))


def test_the_fast_parser_reads_every_shipped_file_as_pyyaml_does():
    from usvuav_msgs_py import params

    assert params._FAST_LOADER is yaml.CSafeLoader  # the pinned PyYAML has libyaml
    files = sorted((ROOT / "config").rglob("*.yaml"))
    assert len(files) > 10
    for f in files:  # repr: 1, 1.0 and True are equal under ==
        assert repr(params.read_yaml_mapping(f, "test")) == repr(yaml.safe_load(f.read_text()) or {}), f


def test_a_file_only_libyaml_refuses_is_read(tmp_path, monkeypatch):
    """Where libyaml refuses a file PyYAML's own parser reads, the file is read: the fast parser
    never refuses what the config reader accepted before it."""
    from usvuav_msgs_py import params

    class Refusing(yaml.CSafeLoader):
        def get_single_data(self):
            raise yaml.YAMLError("libyaml says no")

    monkeypatch.setattr(params, "_FAST_LOADER", Refusing)
    path = tmp_path / "ok.yaml"
    path.write_text("usv_controller:\n  ros__parameters:\n    k_u: 150.0\n")
    assert load_config(scenario=str(path))["usv_controller"]["k_u"] == 150.0


# --- what is applied ----------------------------------------------------------------


def test_valid_override_is_applied():
    base = load_config()
    cfg = load_config(
        overrides={
            "usv_controller": {"k_u": 200.0},
            "quantizer_channel": {"tau_u.rho": 0.5},
            "/**": {"control_period_s": 0.05},
        }
    )
    assert cfg["usv_controller"]["k_u"] == 200.0
    assert cfg["quantizer_channel"]["tau_u.rho"] == 0.5
    assert all(cfg[n]["control_period_s"] == 0.05 for n in SCHEMA)  # shared: every node
    assert cfg["usv_controller"]["k_r"] == base["usv_controller"]["k_r"]  # the rest untouched
    assert cfg["guidance"] == {**base["guidance"], "control_period_s": 0.05}


def test_layers_apply_in_order(tmp_path):
    path = write_scenario(
        tmp_path,
        {
            **node_file("usv_controller", {"k_u": 150.0, "k_r": 5.0e5}),
            "scenario": {"description": "metadata block, ignored"},
        },
    )
    cfg = load_config(scenario=str(path), overrides={"usv_controller": {"k_u": 170.0}})
    assert cfg["usv_controller"]["k_u"] == 170.0  # overrides beat the scenario
    assert cfg["usv_controller"]["k_r"] == 5.0e5  # the scenario beats the defaults


def test_unknown_node_in_overrides_is_an_error():
    with pytest.raises(ConfigError, match="unknown node"):
        load_config(overrides={"usv_controler": {"k_u": -1.0}})


def test_unknown_shared_key_in_overrides_is_an_error():
    with pytest.raises(ConfigError, match="control_period"):
        load_config(overrides={"/**": {"control_period": 0.05}})


def test_bad_shared_value_names_its_source(tmp_path):
    with pytest.raises(ConfigError) as err:
        load_config(overrides={"/**": {"control_period_s": -1.0}})
    assert str(err.value).startswith("overrides:"), str(err.value)


def test_max_steps_follows_from_the_reference():
    cfg = load_config()  # max_steps: 0 in defaults.yaml
    g = cfg["guidance"]
    xs, ys = g["usv.waypoints_x"], g["usv.waypoints_y"]
    length = sum(math.hypot(b - a, d - c) for a, b, c, d in zip(xs, xs[1:], ys, ys[1:]))
    ship = cfg["plant"]["usv.initial_state"]
    to_w1 = math.hypot(ship[0] - xs[0], ship[1] - ys[0])  # the way from the ship to W_1 (a join leg's bound)
    duration = (length + to_w1) / g["usv.u_d"] + g["usv.u_d"] / g["usv.accel_mps2"] + g["usv.u_d"] / g["usv.decel_mps2"]
    assert cfg["plant"]["max_steps"] == math.ceil((3 * duration + 60.0) / cfg["plant"]["control_period_s"])
    profile = load_config("comparison")
    assert profile["plant"]["max_steps"] == math.ceil((3 * 170.0 + 60.0) / 0.1)
    assert load_config(overrides={"plant": {"max_steps": 500}})["plant"]["max_steps"] == 500
