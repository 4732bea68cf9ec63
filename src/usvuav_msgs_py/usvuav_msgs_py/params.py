"""Parameters: loading of `config/` YAML (defaults + scenario + scheme + overrides), merging, and
validation against each node's schema, which is the node's base schema (``schema.SCHEMA``) and the
own parameters of the implementations its selectors name (``schema.SELECTORS``: the law of a
controller, the link of each channel), found through the registry.

Values live only in `config/*.yaml` (an outside plugin's parameters may also default in its own
schema); this module knows what each parameter is and may be, so a bad value stops a node (or
run.sh) before anything starts, with a message naming the file, the parameter and what is allowed.
"""

from __future__ import annotations

import math
import os
import re
from functools import cache
from pathlib import Path

import yaml

from . import registry
from .registry import PluginError, did_you_mean
from .schema import SCHEMA, SELECTORS, SHARED, Selector
from .spec import ConfigError, Spec, check_value  # noqa: F401 (ConfigError: the name every caller imports from here)

# ---------------------------------------------------------------- implementations and their schemas


def implementation(node: str, sel: Selector, name, source: str = ""):
    """The implementation ``name`` that ``node``'s selector ``sel`` names; ConfigError naming the file,
    the parameter and the known names (or the plugin's import error) when there is none."""
    where = f"{source}: " if source else ""
    if not isinstance(name, str):
        raise ConfigError(
            f"{where}{node}.{sel.key} = {name!r} is not allowed: must be the name of a registered "
            f"{registry.WHAT[sel.group]}; known: {', '.join(registry.names(sel.group))}"
        )
    try:
        return registry.load(sel.group, name)
    except PluginError as e:
        raise PluginError(f"{where}{node}.{sel.key} = {name!r} is not allowed: {e}") from None


def implementation_params(impl) -> dict:
    """``impl.PARAMS``: its own parameters {key relative to the selector's prefix: Spec}."""
    params = getattr(impl, "PARAMS", {})
    if not isinstance(params, dict) or not all(isinstance(s, Spec) for s in params.values()):
        raise ConfigError(f"{impl!r}: PARAMS must map parameter names to usvuav_msgs_py.spec.Spec")
    return params


def node_schema(node: str, params: dict, source: str = "") -> dict:
    """{key: Spec} of ``node`` for the implementations its selectors name in ``params``: its base
    schema, then each implementation's PARAMS under the selector's prefix."""
    schema = dict(SCHEMA[node])
    for sel in SELECTORS.get(node, ()):
        if sel.key not in params:
            continue  # reported as missing by validate_node
        impl = implementation(node, sel, params[sel.key], source)
        for k, spec in implementation_params(impl).items():
            if sel.prefix + k in SCHEMA[node]:
                raise ConfigError(
                    f"{source}: {node}.{sel.key} = {params[sel.key]!r} declares {sel.prefix + k!r}, "
                    f"a parameter of {node} itself: rename it in the plugin"
                )
            schema[sel.prefix + k] = spec
    return schema


@cache
def _registered(node: str) -> tuple:
    """(((key, ((implementation name, Spec), ...)), ...), failures) over every registered implementation of
    every selector of ``node``: who declares each key, and the implementations that could not be read
    (a failed import, malformed PARAMS: (group, name, why)), which add nothing here and fail where
    they are selected."""
    out: dict = {}
    failed = []
    for sel in SELECTORS.get(node, ()):
        for name in registry.names(sel.group):
            try:
                params = implementation_params(registry.load(sel.group, name))
            except ConfigError as e:  # PluginError too
                failed.append((sel.group, name, str(e)))
                continue
            for k, spec in params.items():
                out.setdefault(sel.prefix + k, []).append((name, spec))
    return tuple((k, tuple(v)) for k, v in out.items()), tuple(failed)


registry.on_clear(_registered.cache_clear)


def known_params(node: str) -> dict:
    """{key: Spec} of everything ``node`` may be given: its base schema and the parameters of every
    registered implementation of its selectors (a scheme's file may set the law and its gains; the
    defaults hold the gains of laws that another scheme selects). Where several declare a key, the
    first one's Spec (``check_unselected`` accepts what any of them accepts)."""
    return {**{k: specs[0][1] for k, specs in _registered(node)[0]}, **SCHEMA[node]}


def check_unselected(node: str, key: str, value, source: str = ""):
    """``value`` of ``key``, a parameter of an implementation the node does not select: accepted (and
    converted) when one of the implementations that declare it accepts it; else the first one's error,
    naming every one that declares it."""
    specs = dict(_registered(node)[0]).get(key, ())
    first = None
    for _, spec in specs:
        try:
            return check_value(node, key, value, spec, source)
        except ConfigError as e:
            first = first or e
    if first is None:
        raise unknown_param(node, key, source)
    if len(specs) == 1:
        raise first
    raise ConfigError(f"{first} [declared by {', '.join(n for n, _ in specs)}: none accepts it]")


def check_known(node: str, key: str, value, source: str = ""):
    """``value`` of any parameter ``node`` knows (its own, or one of any registered implementation's),
    converted; ConfigError otherwise (a campaign's grid and a scheme's file check their values so)."""
    if key in SCHEMA[node]:
        return check_value(node, key, value, SCHEMA[node][key], source)
    return check_unselected(node, key, value, source)


def effective(cfg: dict) -> dict:
    """{node: params} with only the parameters each node runs with: its own and those of the
    implementations it selects (a run's params.yaml; the gains of the laws it does not run are left out,
    so tuning a baseline does not change another scheme's runs)."""
    return {n: {k: p[k] for k in node_schema(n, p) if k in p} for n, p in cfg.items() if n in SCHEMA}


def unknown_param(node: str, key: str, source: str) -> ConfigError:
    """The error of a parameter ``node`` does not have, with the nearest names it has, and the plugins
    whose parameters are unknown because they could not be read."""
    known = known_params(node)
    failed = _registered(node)[1]
    hint = "".join(
        f" (the {registry.WHAT.get(g, g)} {n!r} could not be read, so its parameters are unknown: {why})"
        for g, n, why in failed
    )
    return ConfigError(f"{source}: unknown parameter {node}.{key}{did_you_mean(key, known)}{hint}")


def validate_node(node: str, params: dict, source: str = "") -> dict:
    """Validate and convert all parameters of one node: every key given is known (``known_params``),
    every parameter of its schema (``node_schema``) is given or has a default, each value is allowed,
    and the rules between them hold (the node's, then each selected implementation's own)."""
    if node not in SCHEMA:
        raise ConfigError(f"{source}: unknown node {node!r}{did_you_mean(node, SCHEMA)} (known: {', '.join(SCHEMA)})")
    schema = node_schema(node, params, source)
    out = {}
    for key, spec in schema.items():
        if key in params:
            out[key] = check_value(node, key, params[key], spec, source)
        elif spec.has_default:  # (checked too: a plugin's default is as fallible as a file's value)
            out[key] = check_value(node, key, spec.default, spec, f"{source} (the default of {key})")
        else:
            raise ConfigError(f"{source}: missing parameter {node}.{key} ({spec.description})")
    for key, value in params.items():  # a parameter of another implementation than the selected: kept, checked
        if key in out or key == "use_sim_time":
            continue
        out[key] = value if key in SCHEMA[node] else check_unselected(node, key, value, source)
    cross_checks(node, out, source)
    for sel in SELECTORS.get(node, ()):
        check = getattr(implementation(node, sel, out[sel.key], source), "check_params", None)
        if check is not None:
            try:
                check(prefixed(out, sel.prefix) if sel.prefix else out)
            except ValueError as e:
                raise ConfigError(f"{source}: {node}.{sel.prefix}{e}") from None
    return out


def cross_checks(node: str, p: dict, source: str = "") -> None:
    """Constraints between a node's own parameters (an implementation's are its ``check_params``)."""

    def fail(msg):
        raise ConfigError(f"{source}: {node}.{msg}")

    if node == "guidance" and p["uav_enabled"]:
        path = implementation(node, SELECTORS["guidance"][0], p["usv.mode"], source)
        if not getattr(path, "HAS_LEGS", False):
            fail(
                f"uav_enabled needs a path with legs (usv.mode = waypoints), not {p['usv.mode']}: the separation "
                "lies on a leg"
            )
    if node == "quantizer_channel":
        for v in ("usv", "uav"):
            a, b = p[f"{v}.faults.outage_start_s"], p[f"{v}.faults.outage_end_s"]
            if len(a) != len(b) or any(e <= s_ for s_, e in zip(a, b)):
                fail(f"{v}.faults.outage_start_s/outage_end_s must pair up, each end after its start")
    if node == "uav_controller":
        if p["F_min"] >= p["F_max"]:
            fail("F_min must be below F_max")
    if node == "plant" and p["internal_step_s"] > p["control_period_s"]:
        fail("internal_step_s must not exceed control_period_s")


def prefixed(params: dict, prefix: str) -> dict:
    """The parameters under ``prefix`` (e.g. "usv."), without it: one node's sub-block."""
    return {k[len(prefix) :]: v for k, v in params.items() if k.startswith(prefix)}


# ---------------------------------------------------------------- files


def config_dir() -> Path:
    """Where `config/` is: $USVUAV_CONFIG_DIR, the ament index share, the source tree (a venv inside the
    checkout), or the install prefix's share (a venv elsewhere: pip puts the data_files there)."""
    env = os.environ.get("USVUAV_CONFIG_DIR")
    if env:
        return Path(env)
    try:
        from ament_index_python.packages import get_package_share_directory

        p = Path(get_package_share_directory("usvuav_msgs_py")) / "config"
        if (p / "defaults.yaml").is_file():
            return p
    except Exception:  # not on an ament index: fall back to the source tree, then the install prefix
        pass
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "config" / "defaults.yaml").is_file():
            return parent / "config"
    import sys

    p = Path(sys.prefix) / "share" / "usvuav_msgs_py" / "config"
    if (p / "defaults.yaml").is_file():
        return p
    raise ConfigError("cannot find config/defaults.yaml: set USVUAV_CONFIG_DIR")


def flatten(d: dict, prefix: str = "") -> dict:
    """A nested mapping as dotted keys: {"a": {"b": 1}} -> {"a.b": 1}."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


# libyaml's parser when PyYAML has it (the pinned wheel does): the same data for every shipped file,
# 7 times faster on defaults.yaml (2.2 against 16.7 ms), read by every node and every run of a
# campaign. A file it refuses is parsed again by PyYAML's own parser: what that one reads is
# returned (a file the pure-Python parser accepts is never refused), and where it refuses too its
# messages say more at the same line and column ("found undefined alias 'x'" where libyaml says
# "found undefined alias").
_FAST_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _load_yaml(text: str):
    try:
        return yaml.load(text, Loader=_FAST_LOADER)
    except yaml.YAMLError as fast_error:
        if _FAST_LOADER is yaml.SafeLoader:
            raise
        try:
            return yaml.load(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError:
            raise
        except Exception:  # e.g. RecursionError on a file nested a thousand levels deep
            raise fast_error from None


def read_yaml_mapping(path: Path, kind: str, top: str = "a mapping") -> dict:
    """The mapping a YAML file holds; raises ConfigError when the ``kind`` file is missing,
    is not YAML, or its top level is not ``top``."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{kind} file not found: {path}")
    try:
        data = _load_yaml(path.read_text()) or {}
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        what = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise ConfigError(f"{path}: not valid YAML{at}: {what} (the file must be a YAML mapping)") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be {top}")
    return data


def read_params_file(path: Path) -> tuple[dict, dict]:
    """Read a ROS 2 params YAML: returns ({node: {param: value}}, shared `/**` params)."""
    path = Path(path)
    data = read_yaml_mapping(path, "scenario", "a mapping of node names")
    layer = {}
    for node, body in data.items():
        if node in ("scenario", "scheme"):
            continue  # metadata blocks: a scenario's (description, schemes), a scheme's (its display)
        if not isinstance(body, dict) or set(body) != {"ros__parameters"}:
            raise ConfigError(f"{path}: {node} must hold exactly one key, ros__parameters")
        if not isinstance(body["ros__parameters"] or {}, dict):
            raise ConfigError(
                f"{path}: {node}.ros__parameters must be a mapping of parameter names to values, "
                f"not {body['ros__parameters']!r}"
            )
        layer[node] = body["ros__parameters"] or {}
    return _check_layer(str(path), layer)


def _check_layer(src: str, layer: dict) -> tuple[dict, dict]:
    """Split {node: params, "/**": shared} into (nodes, shared), flattened, every name known and every
    value of its parameter's type and range (a value a later layer replaces is refused too: a file is
    checked as it is written)."""
    nodes, shared = {}, {}
    for node, params in layer.items():
        if not isinstance(params or {}, dict):
            raise ConfigError(f"{src}: {node} must be a mapping of parameter names to values, not {params!r}")
        params = flatten(params or {})
        if node == "/**":
            for key, value in params.items():
                if key not in SHARED:
                    raise ConfigError(
                        f"{src}: unknown shared parameter /**.{key}{did_you_mean(key, SHARED)} "
                        f"(known: {', '.join(SHARED)})"
                    )
                check_value("/**", key, value, SHARED[key], src)
            shared.update(params)
            continue
        if node not in SCHEMA:
            raise ConfigError(f"{src}: unknown node {node!r}{did_you_mean(node, SCHEMA)} (known: {', '.join(SCHEMA)})")
        known = known_params(node)
        for key, value in params.items():
            if key not in known:
                raise unknown_param(node, key, src)
            check_known(node, key, value, src)
        nodes[node] = params
    return nodes, shared


def scenario_path(name_or_file: str) -> Path:
    p = Path(name_or_file)
    if p.suffix in (".yaml", ".yml") or "/" in name_or_file:
        return p
    return config_dir() / "scenarios" / f"{name_or_file}.yaml"


def load_config(
    scenario: str | None = None,
    overrides: dict | None = None,
    extra_files=(),
    checks: dict | None = None,
    start_check=None,
) -> dict:
    """Defaults, then the scenario file, then each of `extra_files` (e.g. a scheme preset),
    then `overrides` ({node: {k: v}} or {"/**": {...}}).

    ``checks``: {node: f(params)} of the packages that own a rule over a node's parameters (e.g. the
    guidance's: does the separation window fit the path); f raises ValueError naming the parameter,
    reported as a ConfigError naming the file that set that node. ``start_check``: f(cfg) that builds
    what the nodes build at their start; its error's ``node`` (or the start of its message, "node: ")
    names the node whose file is reported.
    Returns {node: validated params} for every node of the schema.
    """
    defaults_file = config_dir() / "defaults.yaml"
    nodes, shared = read_params_file(defaults_file)
    merged = {n: dict(shared, **nodes.get(n, {})) for n in SCHEMA}
    sources = {n: str(defaults_file) for n in SCHEMA}
    layers = []
    if scenario:
        sp = scenario_path(scenario)
        layers.append((str(sp), *read_params_file(sp)))
    for f in extra_files:
        layers.append((str(f), *read_params_file(Path(f))))
    if overrides:
        layers.append(("overrides", *_check_layer("overrides", overrides)))
    for src, lnodes, lshared in layers:
        for n in SCHEMA:
            for k, v in lshared.items():
                if k in SCHEMA[n]:
                    merged[n][k] = v
                    sources[n] = src
            if n in lnodes:
                merged[n].update(lnodes[n])
                sources[n] = src
    out = {n: validate_node(n, merged[n], sources[n]) for n in SCHEMA}
    cross_node_checks(out, sources)
    for node, check in (checks or {}).items():
        try:
            check(out[node])
        except ValueError as e:
            raise ConfigError(f"{sources[node]}: {node}.{e}") from None
    if out["plant"]["max_steps"] == 0:
        out["plant"]["max_steps"] = max_steps_from_reference(out)
    # the plant waits for the link's command ages exactly when the link publishes them: when a fault is on
    out["plant"]["command_ages"] = link_faults_on(out["quantizer_channel"])
    # the ship's law holds its adaptation while what the ship applies is old (the ages of the step before)
    out["usv_controller"]["applied_ages"] = out["plant"]["command_ages"]
    out["usv_controller"]["applied_max_age_s"] = out["plant"]["command_policy.usv.max_age_s"]
    # and the drone's, while the drone flies on its own safe command (levelling, hold, return)
    out["uav_controller"]["applied_ages"] = out["plant"]["command_ages"]
    out["uav_controller"]["applied_max_age_s"] = out["plant"]["command_policy.uav.max_age_s"]
    # the drone's predictor carries the state over the link's known (nominal) delay
    u = out["uav_controller"]
    u["predictor.delay_steps"] = out["quantizer_channel"]["uav.faults.delay_steps"] if u["predictor.enabled"] else 0
    # the drone's own levelling law works within the drone's limits, the ones its controllers know
    pl = out["plant"]
    pl["command_policy.uav.F_max"], pl["command_policy.uav.tau_rp_max"], pl["command_policy.uav.tau_psi_max"] = (
        u["F_max"],
        min(u["tau_phi_max"], u["tau_theta_max"]),
        u["tau_psi_max"],
    )
    if start_check is not None:
        try:
            start_check(out)
        except ValueError as e:
            node = getattr(e, "node", str(e).split(":", 1)[0])
            raise ConfigError(
                f"{sources.get(node, 'the configuration')}: {e} (found before start, building what the nodes build)"
            ) from None
    return out


def path_of(guidance: dict):
    """The path kind ``guidance.usv.mode`` names (``usvuav_guidance.interfaces.PathKind``)."""
    return implementation("guidance", SELECTORS["guidance"][0], guidance["usv.mode"])


def link_faults_on(q: dict) -> bool:
    """Whether any of the link's faults is on (quantizer_channel's parameters): then it publishes the
    command ages (usvuav_control.links.faults.LinkFaultParams.active, on the parameters alone)."""
    return any(
        q[f"{v}.faults.loss_probability"] > 0
        or q[f"{v}.faults.delay_steps"]
        or q[f"{v}.faults.delay_jitter_steps"]
        or q[f"{v}.faults.outage_start_s"]
        for v in ("usv", "uav")
    )


def max_steps_from_reference(cfg: dict) -> int:
    """plant.max_steps = 0: 3 x the reference's duration + 60 s over the control period, the duration
    being the path's own (``PathKind.duration``: the path length / u_d plus the clean start's ramps and
    the way from the ship to W_1, or the yaw-rate profile's length)."""
    g, dt = cfg["guidance"], cfg["plant"]["control_period_s"]
    duration = path_of(g).duration(g, cfg["plant"]["usv.initial_state"][:2])
    return int(math.ceil((3.0 * duration + 60.0) / dt))  # (+ 60 s: sharp turns on a short path take longer)


def cross_node_checks(cfg: dict, sources: dict) -> None:
    """Constraints between the parameters of different nodes: a shared parameter has one value in
    every node (set under ``/**``: a node that flies no drone beside one that does waits forever)."""
    for key in SHARED:
        values = {n: cfg[n][key] for n in cfg if key in cfg[n]}
        if len(set(map(repr, values.values()))) > 1:
            first = next(iter(values))
            other = next(n for n, v in values.items() if repr(v) != repr(values[first]))
            raise ConfigError(
                f"{sources[other]}: {other}.{key} = {values[other]!r} but {first}.{key} = "
                f"{values[first]!r}: {key} is shared by every node, set it once under /**"
            )
    pl = cfg["plant"]
    if pl["free_run"]:
        if pl["realtime_rate"] <= 0:
            raise ConfigError(
                f"{sources['plant']}: plant.realtime_rate = {pl['realtime_rate']:g} is not allowed with "
                "free_run: true: the free run's clock needs a rate R > 0 (run.sh --free-run --rate R)"
            )
        dt_ns, h_ns = round(pl["control_period_s"] * 1e9), round(1e9 / pl["pace.state_rate_hz"])
        if h_ns == 0 or dt_ns % h_ns or h_ns > dt_ns:  # (in ns, as the nodes count: 30 Hz is not 0.1 s / 3)
            raise ConfigError(
                f"{sources['plant']}: plant.pace.state_rate_hz = {pl['pace.state_rate_hz']:g} is not "
                f"allowed: must be a whole multiple of 1 / control_period_s = {1 / pl['control_period_s']:g} Hz "
                "(the controllers' ticks fall on the plant's steps)"
            )
    g, c = cfg["guidance"], cfg["usv_controller"]
    if g["usv.start"] == "from_ship" and g["usv.start_ahead_m"] < c["delta"]:
        raise ConfigError(
            f"{sources['guidance']}: guidance.usv.start_ahead_m = {g['usv.start_ahead_m']:g} is not "
            f"allowed: must be at least usv_controller.delta = {c['delta']:g} (the LVS starts that far "
            f"ahead of the ship, so z_se(0) >= delta and eq (18) asks for no reversal)"
        )


def scenario_name(scenario: str | None) -> str:
    if not scenario:
        return "default"
    return Path(scenario).stem


def params_text(cfg: dict, namespace: str = "") -> str:
    """Validated config as the text of a ROS 2 params file (one section per node, keyed by the
    node's fully qualified name when the system runs under a namespace), with the parameters each
    node runs with (:func:`effective`)."""
    ns = namespace.rstrip("/")
    data = {(f"{ns}/{n}" if ns else n): {"ros__parameters": dict(p)} for n, p in effective(cfg).items()}
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None)


def write_params_file(cfg: dict, path: Path, namespace: str = "") -> None:
    """Write :func:`params_text` of ``cfg`` to ``path``."""
    Path(path).write_text(params_text(cfg, namespace))


def scenario_meta(scenario: str | None) -> dict:
    """The `scenario:` block of a scenario file (description, schemes, ...)."""
    if not scenario:
        return {}
    path = scenario_path(scenario)
    if not path.is_file():
        raise ConfigError(f"scenario file not found: {path}")
    meta = read_yaml_mapping(path, "scenario", "a mapping of node names").get("scenario") or {}
    if not isinstance(meta, dict):
        raise ConfigError(f"{path}: scenario must be a mapping (description, schemes)")
    unknown = set(meta) - {"description", "schemes", "remappings"}
    if unknown:
        raise ConfigError(
            f"{path}: unknown key(s) in scenario: {sorted(unknown)} (known: description, schemes, remappings)"
        )
    check_remappings(meta.get("remappings", []), path)
    return meta


# a ROS 2 topic name, absolute or relative (not private: a rule reaches every node, where ~ differs)
_ROS_NAME = re.compile(r"^/?[A-Za-z][A-Za-z0-9_]*(/[A-Za-z][A-Za-z0-9_]*)*$")


def check_remappings(rules, path) -> None:
    """``scenario.remappings``: ROS remapping rules ``FROM:=TO`` (topic names), given to every node as
    ``--ros-args -r FROM:=TO`` (an external vehicle's topic names: docs/free-run.md)."""
    if not isinstance(rules, list):
        raise ConfigError(f"{path}: scenario.remappings must be a list of 'from:=to' rules")
    for r in rules:
        parts = r.split(":=") if isinstance(r, str) else []
        if len(parts) != 2 or not all(_ROS_NAME.match(x) and "__" not in x for x in parts):
            raise ConfigError(
                f"{path}: scenario.remappings: {r!r} is not allowed: a ROS remapping rule 'from:=to' of two "
                "topic names, absolute or relative, not private (e.g. 'usv/pose:=/wamv/pose')"
            )
