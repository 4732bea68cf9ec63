"""The parameter reference (docs/reference/parameters.md), written from the validation schema.

Every parameter of every node: its key, what it may be (the schema's own ``Spec.allowed``, the text a
refused value's message quotes), its default (config/defaults.yaml, or the implementation's own
default), and its meaning with unit and equation number (the schema's description). A node's base
parameters first, then those of each implementation its selectors can name (a law, a link, a path),
under the selector's prefix. Pure: the page is a function of the schema, the registry and the
defaults, so a test can regenerate it and compare.
"""

from __future__ import annotations

from usvuav_msgs_py import registry
from usvuav_msgs_py.params import flatten, implementation_params, load_config
from usvuav_msgs_py.schema import SCHEMA, SELECTORS
from usvuav_msgs_py.spec import Spec

HEADER = """\
# Parameter reference

<!-- Written by `usvuav-docs parameters docs/reference/parameters.md` from the validation schema
(usvuav_msgs_py/schema.py and each implementation's PARAMS); do not edit by hand:
tests/test_docs.py fails when this page is not what the command writes. -->

Every parameter a node reads, as `config/defaults.yaml` gives it and as run.sh's validation checks
it: a value outside *allowed* stops the run before start with one line naming the file, the
parameter and this range (exit 2). Set any of them in a scenario file
([Your own mission](../own-mission.md)) or on the command line (`run.sh --set node.key=value`).
Units are in brackets in the meaning; *(eq N)* is the paper's equation.

"""


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _default(value) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "`true`" if value else "`false`"
    if isinstance(value, float):
        return f"`{value:g}`"
    if isinstance(value, list | tuple):
        inner = ", ".join(_default(v).strip("`") for v in value)
        return f"`[{inner}]`"
    return f"`{value}`"


def _rows(params: dict, default_of, prefix: str = "") -> list[str]:
    """Table rows of ``params`` under ``prefix``; ``default_of(key, spec)`` gives the default cell."""
    out = []
    for key in sorted(params):
        spec: Spec = params[key]
        out.append(
            f"| `{prefix + key}` | {_cell(spec.allowed())} | {_cell(default_of(key, spec))} | {_cell(spec.description)} |"
        )
    return out


def _own_default(spec: Spec):
    return spec.default if spec.has_default else None


def _defaults_at(defaults: dict, prefix: str = ""):
    """The default cell of a key under ``prefix``: config/defaults.yaml's, else the Spec's own."""
    return lambda key, spec: _default(defaults.get(prefix + key, _own_default(spec)))


def _channel_defaults(defaults: dict, prefixes: list[str]):
    """A link's key over its channels: one value when every channel's default is the same, else each
    channel's."""

    def cell(key, spec):
        vals = [(p.rstrip("."), defaults.get(p + key, _own_default(spec))) for p in prefixes]
        if all(v == vals[0][1] for _, v in vals):
            return _default(vals[0][1])
        return ", ".join(f"{ch}: {_default(v)}" for ch, v in vals)

    return cell


# the packages whose implementations the reference lists (an outside plugin installed in this venv
# documents its own parameters; the page is the same wherever it is written)
OURS = ("usvuav_control", "usvuav_guidance", "usvuav_msgs_py", "usvuav_sim")

TABLE_HEAD = ["| parameter | allowed | default | meaning |", "|---|---|---|---|"]


def page() -> str:
    """The reference page's Markdown."""
    cfg = load_config()
    lines = [HEADER]
    for node in SCHEMA:
        defaults = flatten(cfg.get(node, {}))
        lines += [f"## {node}", ""]
        lines += TABLE_HEAD + _rows(SCHEMA[node], _defaults_at(defaults)) + [""]
        seen_groups = set()
        for sel in SELECTORS.get(node, ()):
            if sel.group in seen_groups:  # the link's six channels: one table per link, CHANNEL. prefix
                continue
            seen_groups.add(sel.group)
            shared = [s for s in SELECTORS[node] if s.group == sel.group]
            prefix = "CHANNEL." if len(shared) > 1 else sel.prefix
            where = (
                f"`CHANNEL.mode` (CHANNEL one of {', '.join(s.prefix.rstrip('.') for s in shared)})"
                if len(shared) > 1
                else f"`{sel.key}`"
            )
            for name in registry.names(sel.group):
                impl = registry.load(sel.group, name)
                if getattr(impl, "__module__", "").split(".")[0] not in OURS:
                    continue
                params = implementation_params(impl)
                lines += [f"### {node}: {registry.WHAT.get(sel.group, sel.group)} `{name}`", ""]
                lines += [f"Read when {where} is `{name}` (entry-point group `{sel.group}`)."]
                if not params:
                    lines += ["", "No parameters of its own.", ""]
                    continue
                dflt = (
                    _channel_defaults(defaults, [s.prefix for s in shared])
                    if len(shared) > 1
                    else _defaults_at(defaults, sel.prefix)
                )
                lines += [""] + TABLE_HEAD + _rows(params, dflt, prefix) + [""]
    return "\n".join(lines).rstrip() + "\n"
