"""`usvuav-bag echo BAG TOPIC [--csv]` and `usvuav-bag export BAG [--topics T ...] --csv DIR`: a bag's
numbers without replaying it (rosbags, no ROS), the way `ros2 bag` and PlotJuggler users get at them:
one row per message, the stamp first (the header's, else the log time), then a column per field
(dotted names; a fixed-size array a column per element, ``name[i]``; a variable-length one a cell of
flow YAML)."""

from __future__ import annotations

import csv
import dataclasses
import sys
from pathlib import Path

import numpy as np

from usvuav_sim.bag.info import NS_PER_S, BagError, open_reader


def _fields(msg) -> list:
    """A message's fields, its constants (upper-case names, e.g. DiagnosticStatus.OK) left out."""
    return [f for f in dataclasses.fields(msg) if f.name != "__msgtype__" and not f.name.isupper()]


def _cell(v) -> str:
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (np.floating, np.integer)):
        return repr(v.item())
    return str(v)


def _flow(v) -> str:
    """A value as one-line YAML (a cell for a variable-length sequence or a message inside one)."""
    if dataclasses.is_dataclass(v):
        return "{" + ", ".join(f"{f.name}: {_flow(getattr(v, f.name))}" for f in _fields(v)) + "}"
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_flow(x) for x in v) + "]"
    return _cell(v)


def flatten(msg, prefix: str = "") -> list[tuple[str, str]]:
    """(dotted field name, text) of every leaf of a rosbags message."""
    out: list[tuple[str, str]] = []
    for f in _fields(msg):
        v, key = getattr(msg, f.name), f"{prefix}{f.name}"
        if dataclasses.is_dataclass(v):
            out += flatten(v, key + ".")
        elif isinstance(v, np.ndarray):  # a fixed-size (or primitive) array: a column per element
            out += [(f"{key}[{i}]", _cell(x)) for i, x in enumerate(v.tolist())]
        elif isinstance(v, (list, tuple)):
            out.append((key, _flow(v)))
        else:
            out.append((key, _cell(v)))
    return out


def stamp_s(msg, log_ns: int) -> float:
    """The message's header stamp [s], else its log time (a Clock's clock; anything without a header)."""
    for holder in (getattr(msg, "header", None), msg):
        st = getattr(holder, "stamp", None) or getattr(holder, "clock", None)
        if st is not None and hasattr(st, "sec"):
            return st.sec + st.nanosec / NS_PER_S
    return log_ns / NS_PER_S


def messages(bag, topics=None):
    """(topic, log time [ns], rosbags message) of ``bag`` in log-time order, for ``topics`` (all by default)."""
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    reader = open_reader(bag)
    try:
        have = {c.topic for c in reader.connections}
        missing = [t for t in (topics or ()) if t not in have]
        if missing:
            raise BagError(f"{bag}: no topic {', '.join(missing)} in the bag (it has: {', '.join(sorted(have))})")
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        for conn, t, raw in reader.messages(connections=conns):
            yield conn.topic, t, store.deserialize_cdr(raw, conn.msgtype)
    finally:
        reader.close()


DIAGNOSTIC_ARRAY = "diagnostic_msgs/msg/DiagnosticArray"


def diagnostic_cells(msg) -> list[tuple[str, str]]:
    """A DiagnosticArray's statuses as ``<name>/level``, ``<name>/message`` and ``<name>/<key>`` for
    each of its key-values (PlotJuggler's names): the guidance's progress, a node's counts, a column
    each."""
    out = [("header.frame_id", msg.header.frame_id)]
    for st in msg.status:
        out += [(f"{st.name}/level", _cell(int(st.level))), (f"{st.name}/message", st.message)]
        out += [(f"{st.name}/hardware_id", st.hardware_id)] if st.hardware_id else []
        out += [(f"{st.name}/{kv.key}", kv.value) for kv in st.values]
    return out


def message_cells(msg) -> list[tuple[str, str]]:
    """A message's (column, text) pairs: ``diagnostic_cells`` for a DiagnosticArray, else ``flatten``."""
    return diagnostic_cells(msg) if msg.__msgtype__ == DIAGNOSTIC_ARRAY else flatten(msg)


def rows(bag, topic: str):
    """The header and then one row per message of ``topic``: stamp_s, log_time_s, the fields. A
    DiagnosticArray topic (/diagnostics, /guidance/status) gets a column per status and key
    (``diagnostic_cells``) over all its messages, empty where a message does not have it."""
    header = None
    diag: list = []
    for _, t, msg in messages(bag, [topic]):
        cells = message_cells(msg)
        if msg.__msgtype__ == DIAGNOSTIC_ARRAY:
            diag.append((repr(stamp_s(msg, t)), repr(t / NS_PER_S), dict(cells)))
            continue
        if header is None:
            header = ["stamp_s", "log_time_s", *(k for k, _ in cells)]
            yield header
        yield [repr(stamp_s(msg, t)), repr(t / NS_PER_S), *(v for _, v in cells)]
    if diag:
        keys = list(dict.fromkeys(k for _, _, cells in diag for k in cells))  # in order of first appearance
        yield ["stamp_s", "log_time_s", *keys]
        for st, lt, cells in diag:
            yield [st, lt, *(cells.get(k, "") for k in keys)]


def echo(bag, topic: str, as_csv: bool, out=None) -> int:
    """Every message of ``topic``: CSV rows (``rows``), or one block of ``field: value`` lines each
    (``---`` between), printed as it is read, a DiagnosticArray's with its own statuses and keys."""
    out = out or sys.stdout
    n = 0
    if as_csv:
        writer = csv.writer(out, lineterminator="\n")
        for i, row in enumerate(rows(bag, topic)):
            writer.writerow(row)
            n = i
        return n
    for _, t, msg in messages(bag, [topic]):
        cells = message_cells(msg)
        head = [("stamp_s", repr(stamp_s(msg, t))), ("log_time_s", repr(t / NS_PER_S))]
        out.write("\n".join(f"{k}: {v}" for k, v in head + cells) + "\n---\n")
        n += 1
    return n


def export(bag, topics, out_dir) -> dict:
    """One CSV per topic in ``out_dir`` (``/usv/pose`` -> ``usv_pose.csv``); {topic: (file, rows)}."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if not topics:
        reader = open_reader(bag)
        try:
            topics = sorted({c.topic for c in reader.connections})
        finally:
            reader.close()
    done = {}
    for topic in topics:
        path = out_dir / (topic.strip("/").replace("/", "_") + ".csv")
        with open(path, "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            n = -1
            for row in rows(bag, topic):
                w.writerow(row)
                n += 1
        done[topic] = (path, max(n, 0))
    return done
