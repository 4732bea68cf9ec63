"""Implementations found by name, as ros2cli finds its verbs: one ``importlib.metadata`` entry-point
group per extension point. The built-in laws and links register through the same groups in their
packages' ``setup.py`` as an outside package does in its ``pyproject.toml``::

    [project.entry-points."usvuav.ship_controller"]
    my_law = "my_package.law:MyShipController"

Nothing here imports an implementation until it is asked for by name, so a plugin adds no
import edge, and one that fails to import stops only the runs that select it.
"""

from __future__ import annotations

import difflib
from functools import cache
from importlib.metadata import entry_points

from .spec import ConfigError

# extension point -> (entry-point group, what one of it is called in messages)
SHIP_CONTROLLER = "usvuav.ship_controller"
AIRCRAFT_CONTROLLER = "usvuav.aircraft_controller"
LINK = "usvuav.link"
PATH = "usvuav.path"
SCHEME = "usvuav.scheme"
WHAT = {
    SHIP_CONTROLLER: "ship controller",
    AIRCRAFT_CONTROLLER: "aircraft controller",
    LINK: "link",
    PATH: "path",
    SCHEME: "scheme",
}


class PluginError(ConfigError):
    """An implementation asked for by name that is not registered, or whose module fails to import."""


@cache
def _all_entry_points():
    """Every installed distribution's entry points, read once (a scan per group costs ~20 ms)."""
    return entry_points()


@cache
def _entry_points(group: str) -> dict:
    """{name: EntryPoint} of ``group`` over every installed distribution (the first of a name wins,
    as importlib.metadata orders them)."""
    out = {}
    for ep in _all_entry_points().select(group=group):
        out.setdefault(ep.name, ep)
    return out


def names(group: str) -> list[str]:
    """The registered names of ``group``, sorted."""
    return sorted(_entry_points(group))


def did_you_mean(name: str, known) -> str:
    """' (did you mean `x`?)' for the nearest of ``known`` (difflib's ratio), else ''."""
    close = difflib.get_close_matches(str(name), list(known), n=2, cutoff=0.6)
    return f" (did you mean {' or '.join(f'`{c}`' for c in close)}?)" if close else ""


def unknown_message(group: str, name: str) -> str:
    """``must be a registered ship controller (did you mean `x`?); known: a, b (entry-point group ...)``:
    the known names listed, as Gymnasium's registry does."""
    known = names(group)
    return (
        f"must be a registered {WHAT.get(group, group)}{did_you_mean(name, known)}; known: "
        f"{', '.join(known) or 'none'} (entry-point group {group})"
    )


@cache
def _load(group: str, name: str):
    ep = _entry_points(group).get(name)
    if ep is None:
        raise PluginError(unknown_message(group, name))
    try:
        return ep.load()
    except Exception as e:  # any failure of the plugin's own import is the plugin's: say which
        raise PluginError(
            f"its plugin ({ep.value}, entry-point group {group}) failed to import: {type(e).__name__}: {e}"
        ) from None


def load(group: str, name: str):
    """The object registered as ``name`` in ``group``; PluginError (one line, naming the known names
    or the import's error; the caller puts the parameter and the name before it) when there is none
    or it cannot be imported."""
    return _load(group, str(name))


_DERIVED_CACHES: list = []  # the cache_clear of what other modules derive from the registry (params, schemes)


def on_clear(cache_clear) -> None:
    """Register a cache built from what the registry finds, so that :func:`clear_cache` clears it too."""
    _DERIVED_CACHES.append(cache_clear)


def clear_cache() -> None:
    """Forget what was found and everything built from it (a process that installs or removes a
    package and goes on)."""
    _all_entry_points.cache_clear()
    _entry_points.cache_clear()
    _load.cache_clear()
    for clear in _DERIVED_CACHES:
        clear()
