"""`usvuav-bag info BAG`: what `ros2 bag info` prints, read with rosbags only (no ROS); the verbs: ``bag.cli``.

A bag is a rosbag2 directory (metadata.yaml + MCAP or sqlite3 files) or one
.mcap / .db3 file. A directory whose metadata.yaml is missing (a recorder that
was killed before closing) is read through its single storage file, like
`ros2 bag reindex` would let you.

Times: the bag's log times are nanoseconds. Our recorder writes the sim-time
stamp as log time, so they are both "seconds since the epoch" (1970 for a sim
run) and sim seconds; both are shown. A bag recorded on wall time shows a
present-day date and a large sim-seconds value.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

NS_PER_S = 1_000_000_000
STORAGE_SUFFIXES = {".mcap": "mcap", ".db3": "sqlite3"}


class BagError(Exception):
    """A path that is not a readable bag."""


def resolve_bag_path(path) -> Path:
    """The path rosbags' Reader opens for ``path`` (directory, or its single storage file)."""
    p = Path(path)
    if not p.exists():
        raise BagError(f"{p}: no such bag (file or directory)")
    if p.is_dir() and not (p / "metadata.yaml").exists():
        files = [f for f in sorted(p.iterdir()) if f.suffix in STORAGE_SUFFIXES]
        if len(files) != 1:
            raise BagError(f"{p}: no metadata.yaml and {len(files)} storage files (.mcap/.db3): not a bag")
        return files[0]
    if p.is_file() and p.suffix not in STORAGE_SUFFIXES:
        raise BagError(f"{p}: not a bag (expected a directory, a .mcap or a .db3 file)")
    return p


def open_reader(path):
    """An opened rosbags Reader on ``path``; raises BagError with a readable message."""
    from rosbags.rosbag2 import Reader
    from rosbags.rosbag2.errors import ReaderError

    p = resolve_bag_path(path)
    reader = Reader(p)
    try:
        reader.open()
    except (ReaderError, OSError, KeyError, ValueError) as e:
        hint = (
            "; its recorder did not close it: `usvuav-bag reindex` makes it whole"
            if p.suffix == ".mcap" and "magic" in str(e)
            else ""
        )
        raise BagError(f"{p}: cannot read the bag: {str(e).rstrip('.')}{hint}") from None
    return reader


def _human_size(n: int) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{n} B"
        n /= 1024.0
    return f"{n:.1f} GiB"  # pragma: no cover


def _date(t_ns: int) -> str:
    """Log time as a UTC date with nanoseconds (ros2 bag info style)."""
    s, ns = divmod(int(t_ns), NS_PER_S)
    return datetime.fromtimestamp(s, tz=UTC).strftime("%b %e %Y %H:%M:%S") + f".{ns:09d} UTC"


def bag_info(path) -> dict:
    """Summary of a bag, as ``ros2 bag info`` shows it.

    Returns
    -------
    dict with keys
        path, files (list of {path, size_bytes}), bag_size_bytes, storage_id,
        ros_distro, compression_format, compression_mode,
        message_count, start_ns, end_ns, duration_ns (= last - first log time),
        start_s, end_s, duration_s (seconds; log times are sim time in our bags),
        start_date, end_date (UTC), topics (list of {name, type, count,
        serialization_format, type_hash}, in the bag's order).
    """
    p = resolve_bag_path(path)
    reader = open_reader(p)
    try:
        topics: dict = {}
        for c in reader.connections:
            fmt = getattr(c.ext, "serialization_format", "cdr")
            t = topics.setdefault(
                c.topic,
                {
                    "name": c.topic,
                    "type": c.msgtype,
                    "count": 0,
                    "serialization_format": fmt,
                    "type_hash": c.digest or "",
                },
            )
            t["count"] += c.msgcount
        meta = _directory_metadata(p)
        if meta is not None:
            count = int(meta["message_count"])
            start = int(meta["starting_time"]["nanoseconds_since_epoch"]) if count else 0
            duration = int(meta["duration"]["nanoseconds"]) if count else 0
            storage_id = meta["storage_identifier"]
            files = [p / Path(f).name for f in meta["relative_file_paths"]]
            compression = (meta.get("compression_format") or "", meta.get("compression_mode") or "")
        else:  # one storage file: scan it for the exact first and last log times
            count, start, last = 0, None, None
            for _, t_ns, _ in reader.messages():
                count += 1
                start = t_ns if start is None else min(start, t_ns)
                last = t_ns if last is None else max(last, t_ns)
            start = start or 0
            duration = (last - start) if count else 0
            storage_id = STORAGE_SUFFIXES[p.suffix]
            files = [p]
            compression = ("", "")
        ros_distro = reader.ros_distro
    finally:
        reader.close()
    file_rows = [{"path": str(f.name), "size_bytes": f.stat().st_size if f.exists() else 0} for f in files]
    size = sum(f["size_bytes"] for f in file_rows)  # the storage files, as ros2 bag info counts
    end = start + duration
    return {
        "path": str(p),
        "files": file_rows,
        "bag_size_bytes": size,
        "storage_id": storage_id,
        "ros_distro": ros_distro or "",
        "compression_format": compression[0],
        "compression_mode": compression[1],
        "message_count": count,
        "start_ns": start,
        "end_ns": end,
        "duration_ns": duration,
        "start_s": start / NS_PER_S,
        "end_s": end / NS_PER_S,
        "duration_s": duration / NS_PER_S,
        "start_date": _date(start),
        "end_date": _date(end),
        "topics": list(topics.values()),
    }


def _directory_metadata(p: Path) -> dict | None:
    if not p.is_dir():
        return None
    import yaml

    return yaml.safe_load((p / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def _when(date: str, t_s: float) -> str:
    return f"{date} ({t_s:.9f} s since epoch; sim t = {t_s:.3f} s)"


def format_info(info: dict) -> str:
    """The text of `usvuav-bag info` (the layout of `ros2 bag info`)."""
    label = "{:<19}".format
    lines = [
        label("Files:") + ("\n" + " " * 19).join(f["path"] for f in info["files"]),
        label("Bag size:") + _human_size(info["bag_size_bytes"]),
        label("Storage id:") + info["storage_id"],
        label("ROS Distro:") + (info["ros_distro"] or "unknown"),
        label("Duration:") + f"{info['duration_ns'] / NS_PER_S:.9f}s",
        label("Start:") + _when(info["start_date"], info["start_s"]),
        label("End:") + _when(info["end_date"], info["end_s"]),
        label("Messages:") + str(info["message_count"]),
    ]
    if info["compression_mode"]:
        lines.append(label("Compression:") + f"{info['compression_format']} ({info['compression_mode']})")
    rows = info["topics"]
    if not rows:
        lines.append(label("Topic information:"))
    name_w = max((len(t["name"]) for t in rows), default=0)
    type_w = max((len(t["type"]) for t in rows), default=0)
    for i, t in enumerate(rows):
        head = label("Topic information:") if i == 0 else " " * 19
        lines.append(
            f"{head}Topic: {t['name']:<{name_w}} | Type: {t['type']:<{type_w}} | "
            f"Count: {t['count']} | Serialization Format: {t['serialization_format']}"
        )
    return "\n".join(lines)
