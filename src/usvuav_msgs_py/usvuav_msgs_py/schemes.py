"""Schemes are data: a scheme is a ship law, a drone law and a link per channel, one YAML file that
sets them (a params file like a scenario's) with a ``scheme:`` block saying how it is shown.

    scheme:
      title: "LOS-PID, hysteresis quantizer"   # in tables and legends
      short: "PID+Q"                           # in narrow columns and claims
      color: tab:purple                        # a matplotlib colour
      line: ["-.", 1.6]                        # line style and width in the figures
      paper: null                              # which column of the paper's Table 1 it is, if any
      description: "..."
    usv_controller:
      ros__parameters:
        law: los_pid
    quantizer_channel:
      ros__parameters:
        tau_u: {mode: hysteresis}
        tau_r: {mode: hysteresis}

A scheme is found by name: ``config/schemes/NAME.yaml``, then an installed package's entry point
in the group ``usvuav.scheme`` (its object a path to the file, or a function returning one); or
given as a path to a file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

from . import registry
from .params import check_known, config_dir, read_params_file, read_yaml_mapping
from .registry import SCHEME, PluginError, did_you_mean
from .schema import SELECTORS
from .spec import ConfigError

# the paper's three, in the order of its Table 1 (their values and claims apply only to them)
PAPER_SCHEMES = ("proposed", "static_trigger", "adaptive_fuzzy")
LINE_STYLES = ("-", "--", ":", "-.")
DISPLAY_KEYS = ("title", "short", "color", "line", "paper", "description")
CUSTOM = "custom"  # the scheme of a configuration that matches no known scheme


@dataclass(frozen=True)
class Scheme:
    name: str
    path: Path | None
    title: str
    short: str
    color: str | None = None  # None: the figure's colour cycle
    line: tuple = ("-", 1.6)
    paper: str | None = None  # one of PAPER_SCHEMES, or None
    description: str = ""
    settings: dict = field(default_factory=dict)  # {node: {key: validated value}}

    def matches(self, cfg: dict) -> bool:
        """Every parameter the scheme sets has its value in ``cfg`` ({node: params}), and every law,
        link and path it leaves alone is the defaults' (a drone law or a link it does not name changed
        makes another scheme)."""
        if not all(cfg.get(node, {}).get(k) == v for node, ps in self.settings.items() for k, v in ps.items()):
            return False
        for node, key, default in _default_selectors():
            if key in self.settings.get(node, {}) or key not in cfg.get(node, {}):
                continue
            if node == "uav_controller" or key in UAV_LINK_MODES:
                if not cfg.get("plant", {}).get("uav_enabled", True):
                    continue  # the drone does not fly: its law and links are not part of the run
            if cfg[node][key] != default:
                return False
        return True


UAV_LINK_MODES = ("f_f.mode", "tau_phi.mode", "tau_theta.mode", "tau_psi.mode")


SCHEME_NODES = ("usv_controller", "uav_controller", "quantizer_channel")  # what a scheme is made of (not the path)


@cache
def _default_selectors() -> tuple:
    """((node, selector key, its value in config/defaults.yaml), ...) of the laws and links."""
    nodes, _ = read_params_file(config_dir() / "defaults.yaml")
    return tuple((n, sel.key, nodes.get(n, {}).get(sel.key)) for n in SCHEME_NODES for sel in SELECTORS.get(n, ()))


def builtin_names() -> list[str]:
    """The schemes of config/schemes/, the paper's three first (Table 1's order), then by name."""
    d = config_dir() / "schemes"
    names = sorted(p.stem for p in d.glob("*.yaml")) if d.is_dir() else []
    return [n for n in PAPER_SCHEMES if n in names] + [n for n in names if n not in PAPER_SCHEMES]


def in_order(names) -> list[str]:
    """The schemes ``names`` without repeats, the paper's three first in Table 1's order, then the
    others as given: the order of every table's columns and every figure's legend."""
    names = list(dict.fromkeys(names))
    return [s for s in PAPER_SCHEMES if s in names] + [s for s in names if s not in PAPER_SCHEMES]


def known_names() -> list[str]:
    """Every scheme found by name: the built-in files, then the installed packages' entry points."""
    out = builtin_names()
    return out + [n for n in registry.names(SCHEME) if n not in out]


def scheme_path(name: str) -> Path:
    """The file of scheme ``name`` (a name, or a path to a YAML file); ConfigError with the known names."""
    s = str(name)
    if s.endswith((".yaml", ".yml")) or "/" in s:
        p = Path(s)
        if not p.is_file():
            raise ConfigError(f"scheme file not found: {p}")
        return p
    p = config_dir() / "schemes" / f"{s}.yaml"
    if p.is_file():
        return p
    if s in registry.names(SCHEME):
        try:
            obj = registry.load(SCHEME, s)
            path = Path(obj() if callable(obj) else obj)
        except PluginError as e:
            raise ConfigError(f"scheme {s!r}: {e}") from None
        except Exception as e:  # the entry point's object is not a path, or its function fails
            raise ConfigError(
                f"scheme {s!r} (entry-point group {SCHEME}): its entry point gives no file: {type(e).__name__}: {e}"
            ) from None
        if not path.is_file():
            raise ConfigError(f"scheme {s!r} (entry-point group {SCHEME}): its file {path} does not exist")
        return path
    known = known_names()
    raise ConfigError(
        f"unknown scheme {s!r}{did_you_mean(s, known)}: known: {', '.join(known)} "
        f"(config/schemes/*.yaml, or a package's entry point in {SCHEME}, or a path to a file)"
    )


def _display(path: Path, name: str, block) -> dict:
    if block is None:
        block = {}
    if not isinstance(block, dict):
        raise ConfigError(f"{path}: scheme must be a mapping ({', '.join(DISPLAY_KEYS)})")
    for k in block:
        if k not in DISPLAY_KEYS:
            raise ConfigError(
                f"{path}: unknown key scheme.{k}{did_you_mean(k, DISPLAY_KEYS)} (known: {', '.join(DISPLAY_KEYS)})"
            )
    out = {
        "title": str(block.get("title", name)),
        "short": str(block.get("short", block.get("title", name))),
        "color": block.get("color"),
        "description": str(block.get("description", "")),
        "paper": block.get("paper"),
    }
    if out["color"] is not None and not isinstance(out["color"], str):
        raise ConfigError(f"{path}: scheme.color must be a matplotlib colour name, e.g. tab:red")
    if out["paper"] is not None and out["paper"] not in PAPER_SCHEMES:
        raise ConfigError(
            f"{path}: scheme.paper = {out['paper']!r} must be one of {', '.join(PAPER_SCHEMES)} "
            "(the column of the paper's Table 1 this scheme is), or left out"
        )
    line = block.get("line", ["-", 1.6])
    if (
        not isinstance(line, (list, tuple))
        or len(line) != 2
        or line[0] not in LINE_STYLES
        or isinstance(line[1], bool)
        or not isinstance(line[1], (int, float))
        or not line[1] > 0
    ):
        raise ConfigError(
            f"{path}: scheme.line = {line!r} must be [style, width], style one of {', '.join(LINE_STYLES)}, width > 0"
        )
    out["line"] = (line[0], float(line[1]))
    return out


@cache
def load_scheme(name: str) -> Scheme:
    """Scheme ``name`` (a name or a file), its settings checked against the nodes' parameters."""
    path = scheme_path(name)
    key = Path(name).stem if str(name).endswith((".yaml", ".yml")) else str(name)
    meta = read_yaml_mapping(path, "scheme", "a mapping of node names").get("scheme")
    nodes, shared = read_params_file(path)
    if shared:
        raise ConfigError(f"{path}: a scheme sets node parameters, not shared /** ones ({', '.join(shared)})")
    settings = {n: {k: check_known(n, k, v, str(path)) for k, v in ps.items()} for n, ps in nodes.items()}
    sch = Scheme(name=key, path=path, settings=settings, **_display(path, key, meta))
    if str(name).endswith((".yaml", ".yml")):  # a file given by path: its name must not shadow a known scheme's
        try:
            known = scheme_path(key)
        except ConfigError:
            known = None
        if known is not None and known.resolve() != path.resolve():
            raise ConfigError(
                f"{path}: a scheme file named {key!r} shadows the scheme {key!r} ({known}): rename "
                "the file (a scheme's name is its file's stem)"
            )
        _FROM_FILES[key] = sch
    return sch


_FROM_FILES: dict = {}  # schemes this process loaded from a path, by name (their display block for the report)


registry.on_clear(load_scheme.cache_clear)
registry.on_clear(_default_selectors.cache_clear)


def scheme_file(name: str) -> Path:
    """The file of scheme ``name``, checked (``load_scheme``): the layer a run of that scheme adds."""
    return load_scheme(name).path


def scheme_of(cfg: dict) -> str:
    """The name of the first known scheme (``known_names`` order) whose every setting ``cfg`` has,
    else ``custom``: what a run without a named scheme was."""
    for n in known_names():
        try:
            if load_scheme(n).matches(cfg):
                return n
        except ConfigError:
            continue  # a broken outside scheme is not this run's
    return CUSTOM


def display(name: str | None) -> Scheme:
    """How scheme ``name`` is shown; a name that is no known scheme (``custom``, a run of another
    version) gets its own name as title and the figure's colour cycle."""
    if name in _FROM_FILES:
        return _FROM_FILES[name]
    if name:
        try:
            return load_scheme(name)
        except ConfigError:
            pass
    return Scheme(name=str(name or CUSTOM), path=None, title=str(name or CUSTOM), short=str(name or CUSTOM))
