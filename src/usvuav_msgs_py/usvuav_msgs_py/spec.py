"""A parameter's specification (type, range, description, default) and the check of one value
against it: the language every schema of usvuav is written in (the nodes' base schemas in
``schema``, each law's and link's own beside its code)."""

from __future__ import annotations

import math
from dataclasses import dataclass

INF = math.inf
REQUIRED = object()  # Spec.default of a parameter that config/ YAML must give


class ConfigError(ValueError):
    """A configuration problem; the message names the file, node and parameter."""


@dataclass(frozen=True)
class Spec:
    kind: str  # float | int | bool | str | float_array | str_array
    description: str
    lo: float = -INF  # inclusive bounds unless open_lo / open_hi
    hi: float = INF
    open_lo: bool = False
    open_hi: bool = False
    choices: tuple = ()
    min_len: int = 0
    default: object = REQUIRED  # used where no config layer gives the parameter (an outside plugin's)

    @property
    def has_default(self) -> bool:
        return self.default is not REQUIRED

    def allowed(self) -> str:
        if self.choices:
            return "one of " + ", ".join(self.choices)
        if self.kind in ("str", "bool", "str_array"):
            return self.kind
        lo = "(" if self.open_lo or self.lo == -INF else "["
        hi = ")" if self.open_hi or self.hi == INF else "]"
        fmt = (lambda v: str(int(v)) if math.isfinite(v) else f"{v:g}") if self.kind == "int" else (lambda v: f"{v:g}")
        rng = f"{lo}{fmt(self.lo)}, {fmt(self.hi)}{hi}"
        if self.kind == "float_array":
            return f"a list of at least {self.min_len} finite numbers in {rng}"
        return f"a finite {self.kind} in {rng}"


def F(desc, lo=-INF, hi=INF, open_lo=False, open_hi=False, default=REQUIRED):
    return Spec("float", desc, lo, hi, open_lo, open_hi, default=default)


def POS(desc, default=REQUIRED):
    return Spec("float", desc, 0.0, INF, open_lo=True, default=default)


def NONNEG(desc, default=REQUIRED):
    return Spec("float", desc, 0.0, INF, default=default)


def I(desc, lo=-INF, hi=INF, default=REQUIRED):
    return Spec("int", desc, lo, hi, default=default)


def S(desc, choices=(), default=REQUIRED):
    return Spec("str", desc, choices=tuple(choices), default=default)


def A(desc, min_len=1, lo=-INF, hi=INF, default=REQUIRED):
    return Spec("float_array", desc, lo, hi, min_len=min_len, default=default)


def B(desc, default=REQUIRED):
    return Spec("bool", desc, default=default)


def check_value(node: str, name: str, value, spec: Spec, source: str = ""):
    """Return the value converted to its kind, or raise ConfigError naming it."""
    where = f"{source}: " if source else ""
    label = f"{where}{node}.{name}"

    def bad(why=""):
        return ConfigError(f"{label} = {value!r} is not allowed{why}: must be {spec.allowed()} ({spec.description})")

    def num(v):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise bad(" (not a number)")
        v = float(v)
        if not math.isfinite(v):
            raise bad(" (not finite)")
        lo_ok = v > spec.lo if spec.open_lo else v >= spec.lo
        hi_ok = v < spec.hi if spec.open_hi else v <= spec.hi
        if not (lo_ok and hi_ok):
            raise bad()
        return v

    k = spec.kind
    if k == "float":
        return num(value)
    if k == "int":
        v = num(value)
        if v != int(v):
            raise bad(" (not an integer)")
        return int(v)
    if k == "bool":
        if not isinstance(value, bool):
            raise bad()
        return value
    if k == "str":
        if not isinstance(value, str) or (spec.choices and value not in spec.choices):
            raise bad()
        return value
    if k == "str_array":
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
            raise bad()
        return list(value)
    if k == "float_array":
        if not isinstance(value, (list, tuple)) or len(value) < spec.min_len:
            raise bad(f" (need at least {spec.min_len} values)")
        return [num(v) for v in value]
    raise AssertionError(k)
