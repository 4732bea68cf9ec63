"""A campaign file: read, validated (every key and value before anything runs) and expanded into its
runs (scheme x grid point x seed), each with its configuration. The file's format: the docstring of
``usvuav_sim.campaign``."""

from __future__ import annotations

import itertools
from pathlib import Path

from usvuav_msgs_py import params as P
from usvuav_msgs_py.params import ConfigError, scenario_meta
from usvuav_msgs_py.registry import did_you_mean
from usvuav_msgs_py.schema import SELECTORS
from usvuav_msgs_py.schemes import load_scheme
from usvuav_sim.analysis.table1 import INDICES, UAV_INDICES
from usvuav_sim.run.system import load_system_config

TOP_KEYS = (
    "name",
    "description",
    "base",
    "schemes",
    "grid",
    "scheme_grids",
    "set",
    "seeds",
    "keep_bags",
    "wall_limit_s",
    "figure",
)


def _split_key(key: str, src: str) -> tuple[str, str]:
    """'node.param' -> (node, param), checked against the node's known parameters (its own and those of
    every registered law or link it may select: ``params.known_params``)."""
    if not isinstance(key, str) or "." not in key:
        raise ConfigError(f"{src}: grid key {key!r} must be 'node.param'")
    node, param = key.split(".", 1)
    if node not in P.SCHEMA:
        raise ConfigError(
            f"{src}: unknown config key {key!r}: unknown node {node!r}"
            f"{did_you_mean(node, P.SCHEMA)} (known: {', '.join(P.SCHEMA)})"
        )
    if param not in P.known_params(node):
        raise ConfigError(
            f"{src}: unknown config key {key!r}: {node} has no parameter {param!r}"
            f"{did_you_mean(param, P.known_params(node))}"
        )
    return node, param


def _check(node: str, param: str, value, src: str):
    """One value of a grid or ``set`` against its parameter's Spec (a law's name: against the registry)."""
    P.check_known(node, param, value, src)
    for sel in SELECTORS.get(node, ()):
        if sel.key == param:
            P.implementation(node, sel, value, src)


def _check_grid(grid, src: str) -> list:
    """{'k1, k2': [values]} -> [((k1, k2), [values])], every key and value checked."""
    if grid is None:
        return []
    if not isinstance(grid, dict):
        raise ConfigError(f"{src}: must be a mapping of config keys to lists of values")
    axes = []
    for axis, values in grid.items():
        keys = tuple(k.strip() for k in str(axis).split(","))
        for k in keys:
            node, param = _split_key(k, src)
            if not isinstance(values, list) or not values:
                raise ConfigError(f"{src}: {axis}: needs a non-empty list of values")
            for v in values:
                _check(node, param, v, src)
        axes.append((keys, list(values)))
    return axes


def _check_figure(fig, src: str):
    """The optional ``figure`` block: {x: index, y: index or [indexes], paper: bool, file: name.png}."""
    if fig is None:
        return None
    if not isinstance(fig, dict) or not {"x", "y"} <= set(fig) or set(fig) - {"x", "y", "paper", "file"}:
        raise ConfigError(f"{src}: must be a mapping with x, y and optionally paper, file")
    ys = fig["y"] if isinstance(fig["y"], list) else [fig["y"]]
    for k in [fig["x"], *ys]:
        if k not in INDICES and k not in UAV_INDICES:
            raise ConfigError(
                f"{src}: {k!r} is not an index of results.csv (known: {', '.join(INDICES)}; "
                f"with the drone on: {', '.join(UAV_INDICES)})"
            )
    if not isinstance(fig.get("paper", False), bool):
        raise ConfigError(f"{src}: paper must be true or false")
    name = str(fig.get("file", "figure.png"))
    if "/" in name or not name.endswith(".png"):
        raise ConfigError(f"{src}: file {name!r} must be a .png name without folders")
    return {"x": fig["x"], "y": ys, "paper": bool(fig.get("paper", False)), "file": name}


def load_campaign(path) -> dict:
    """Read and validate a campaign file; raises ConfigError naming the bad key."""
    path = Path(path)
    data = P.read_yaml_mapping(path, "campaign")
    for k in data:
        if k not in TOP_KEYS:
            raise ConfigError(f"{path}: unknown key {k!r} (known: {', '.join(TOP_KEYS)})")
    if "base" not in data:
        raise ConfigError(f"{path}: missing key 'base' (the base scenario)")
    base = str(data["base"])
    bp = P.scenario_path(base)
    if bp.suffix in (".yaml", ".yml") and not bp.is_absolute() and not bp.is_file():
        bp = path.parent / bp
    if not bp.is_file():
        raise ConfigError(f"{path}: base: scenario file not found: {bp}")
    base = str(bp.resolve())
    schemes = data.get("schemes")
    if schemes is None:
        schemes = list(P.scenario_meta(base).get("schemes", [])) or [None]
    if not isinstance(schemes, list) or not schemes:
        raise ConfigError(f"{path}: schemes must be a non-empty list (or left out)")
    schemes = list(schemes)
    scheme_paths = {}
    for i, s in enumerate(schemes):
        if s is not None:
            sp = Path(str(s))
            if str(s).endswith((".yaml", ".yml")) and not sp.is_absolute() and not sp.is_file():
                s = str(path.parent / sp)  # a scheme file beside the campaign file
            sch = load_scheme(s)  # raises for an unknown scheme
            if sch.name in scheme_paths:
                raise ConfigError(
                    f"{path}: schemes: {sch.name!r} twice ({scheme_paths[sch.name]} and {sch.path}): "
                    "each scheme once (a scheme's name is its file's stem)"
                )
            schemes[i] = sch.name
            scheme_paths[sch.name] = str(sch.path)
    from usvuav_sim.analysis.figures import check_scheme_colors

    try:
        check_scheme_colors([s for s in schemes if s is not None])
    except ValueError as e:
        raise ConfigError(str(e)) from None
    grid = _check_grid(data.get("grid"), f"{path}: grid")
    sg = data.get("scheme_grids") or {}
    if not isinstance(sg, dict):
        raise ConfigError(f"{path}: scheme_grids must map scheme names to grids")
    scheme_grids = {}
    for s, g in sg.items():
        if s not in schemes:
            raise ConfigError(f"{path}: scheme_grids: scheme {s!r} is not in schemes ({schemes})")
        scheme_grids[s] = _check_grid(g, f"{path}: scheme_grids.{s}")
    fixed = data.get("set") or {}
    if not isinstance(fixed, dict):
        raise ConfigError(f"{path}: set must map config keys to values")
    for k, v in fixed.items():
        node, param = _split_key(k, f"{path}: set")
        _check(node, param, v, f"{path}: set")
    seeds = data.get("seeds")
    if isinstance(seeds, dict) and set(seeds) == {"from", "to"}:
        seeds = list(range(int(seeds["from"]), int(seeds["to"]) + 1))
    if not isinstance(seeds, list) or not seeds:
        raise ConfigError(f"{path}: seeds must be a non-empty list of integers")
    for s in seeds:
        P.check_value("plant", "seed", s, P.SHARED["seed"], f"{path}: seeds")
    if len(set(seeds)) != len(seeds):
        raise ConfigError(f"{path}: seeds: duplicates in {seeds}")
    keep = data.get("keep_bags", False)
    if not isinstance(keep, bool):
        raise ConfigError(f"{path}: keep_bags must be true or false")
    wall = data.get("wall_limit_s", 3600.0)
    if isinstance(wall, bool) or not isinstance(wall, (int, float)) or not wall > 0:
        raise ConfigError(f"{path}: wall_limit_s must be a number > 0")
    figure = _check_figure(data.get("figure"), f"{path}: figure")
    name = str(data.get("name") or path.stem)
    if not name or "/" in name:
        raise ConfigError(f"{path}: name {name!r} must be a non-empty folder name")
    return {
        "name": name,
        "description": str(data.get("description", "")),
        "path": str(path),
        "base": base,
        "schemes": schemes,
        "scheme_paths": scheme_paths,
        "grid": grid,
        "scheme_grids": scheme_grids,
        "set": dict(fixed),
        "seeds": [int(s) for s in seeds],
        "keep_bags": keep,
        "wall_limit_s": float(wall),
        "figure": figure,
    }


def grid_keys(campaign: dict) -> list:
    """Every config key any grid sweeps, in file order (the grid columns of results.csv)."""
    out = []
    for keys, _ in campaign["grid"] + [a for g in campaign["scheme_grids"].values() for a in g]:
        out += [k for k in keys if k not in out]
    return out


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def expand(campaign: dict) -> list:
    """Every run of the campaign: [{name, scheme, seed, grid: {key: value}, overrides}]."""
    runs = []
    for scheme in campaign["schemes"]:
        axes = campaign["grid"] + campaign["scheme_grids"].get(scheme, [])
        for point in itertools.product(*[vals for _, vals in axes]) if axes else [()]:
            grid = {k: v for (keys, _), v in zip(axes, point) for k in keys}
            for seed in campaign["seeds"]:
                ov: dict = {}
                for k, v in {**campaign["set"], **grid}.items():
                    node, param = k.split(".", 1)
                    ov.setdefault(node, {})[param] = v
                ov.setdefault("/**", {})["seed"] = seed
                label = "__".join(
                    [scheme or "base"]
                    + [f"{'+'.join(k.split('.', 1)[1] for k in ks)}={_fmt(v)}" for (ks, _), v in zip(axes, point)]
                    + [f"seed{seed}"]
                )
                runs.append({"name": label, "scheme": scheme, "seed": seed, "grid": grid, "overrides": ov})
    return runs


def config_of(campaign: dict, spec: dict) -> dict:
    extra = [campaign["scheme_paths"][spec["scheme"]]] if spec["scheme"] else []
    cfg = load_system_config(campaign["base"], spec["overrides"], extra)
    if cfg["plant"]["free_run"]:
        raise ConfigError(
            f"campaign {campaign['name']}: free_run is not allowed: a campaign's runs are lock-step, in one "
            "process each (the free run is run.sh --free-run's, one process per node on the wall clock)"
        )
    if scenario_meta(campaign["base"]).get("remappings"):
        raise ConfigError(
            f"campaign {campaign['name']}: the base scenario's remappings are not allowed: a campaign's runs "
            "are the project's own nodes and plant, in one process each"
        )
    cfg["foxglove_bridge"]["enabled"] = False  # (a live viewer is run.sh --viz's: not one per campaign run)
    return cfg
