"""`usvuav-bag`: inspect a bag without ROS (rosbags), the verbs of `ros2 bag` a user reaches for first.

- ``info BAG [--json]``: the summary `ros2 bag info` prints (``bag.info``);
- ``echo BAG TOPIC [--csv]``: every message of a topic, the stamp first (``bag.export``);
- ``export BAG --csv DIR [--topics T ...]``: one CSV per topic (``bag.export``);
- ``reindex BAG``: a bag its recorder did not close (killed) made whole again (``bag.reindex``).

A bag that cannot be read ends the command with one line on stderr and exit code 2."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from usvuav_sim.bag.info import BagError, bag_info, format_info


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="usvuav-bag", description="Inspect rosbag2 bags (rosbags, no ROS needed).")
    sub = ap.add_subparsers(dest="verb", required=True)
    p_info = sub.add_parser("info", help="summary of a bag, like `ros2 bag info`")
    p_info.add_argument("bag", type=Path, help="bag directory, or a .mcap / .db3 file")
    p_info.add_argument("--json", action="store_true", help="print the summary as JSON")
    p_echo = sub.add_parser("echo", help="print every message of a topic (the stamp first), or --csv rows")
    p_echo.add_argument("bag", type=Path, help="bag directory, or a .mcap / .db3 file")
    p_echo.add_argument("topic", help="topic name, e.g. /usv/pose")
    p_echo.add_argument("--csv", action="store_true", help="one CSV row per message, a header first")
    p_exp = sub.add_parser("export", help="one CSV per topic in a folder (stamp first, a column per field)")
    p_exp.add_argument("bag", type=Path, help="bag directory, or a .mcap / .db3 file")
    p_exp.add_argument("--csv", type=Path, required=True, metavar="DIR", help="folder for the CSV files")
    p_exp.add_argument("--topics", nargs="+", help="the topics (default: every topic)")
    p_re = sub.add_parser(
        "reindex",
        help="make a bag its recorder did not close whole again, like "
        "`ros2 bag reindex` (what reached the disk is kept)",
    )
    p_re.add_argument("bag", type=Path, help="bag directory (one .mcap file, with or without metadata.yaml)")
    return ap


def _run(args) -> int:
    if args.verb == "info":
        info = bag_info(args.bag)
        if args.json:
            import json

            print(json.dumps(info, indent=2))
        else:
            print(format_info(info))
        return 0
    if args.verb == "reindex":
        from usvuav_sim.bag import reindex

        if reindex.is_whole(args.bag):
            print(
                f"usvuav-bag: {args.bag}: already whole (closed by its recorder, or reindexed), nothing to do",
                file=sys.stderr,
            )
            return 0
        r = reindex.reindex(args.bag)
        print(
            f"usvuav-bag: {args.bag}: reindexed, {r['messages']} messages of {len(r['topics'])} topics, "
            f"to log time {r['end_ns'] / 1e9:.3f} s ({r['unread_bytes']} bytes of a record cut short left out)",
            file=sys.stderr,
        )
        return 0
    from usvuav_sim.bag import export

    if args.verb == "echo":
        export.echo(args.bag, args.topic, args.csv)
        return 0
    for topic, (path, n) in export.export(args.bag, args.topics, args.csv).items():
        print(f"usvuav-bag: {topic}: {n} rows -> {path}", file=sys.stderr)
    return 0


def main(argv=None) -> None:
    args = _parser().parse_args(argv)
    try:
        sys.exit(_run(args))
    except BagError as e:
        print(f"usvuav-bag: {e}", file=sys.stderr)
        sys.exit(2)
    except BrokenPipeError:  # `usvuav-bag echo ... | head`
        sys.exit(0)


if __name__ == "__main__":
    main()
