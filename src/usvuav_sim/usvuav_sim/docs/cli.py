"""usvuav-docs: write the guide's generated pages.

usvuav-docs parameters [OUT]   the parameter reference from the validation schema (stdout without OUT)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from usvuav_msgs_py.params import ConfigError

from . import parameters, results


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="usvuav-docs", description="Write the guide's generated pages.")
    sub = ap.add_subparsers(dest="verb", required=True)
    p = sub.add_parser("parameters", help="the parameter reference from the validation schema")
    p.add_argument("out", nargs="?", help="the page to write (default: stdout)")
    r = sub.add_parser("results", help="the results pages from a run's and campaigns' outputs")
    r.add_argument("out_dir", help="the folder of the pages (docs/results)")
    r.add_argument("--mission", help="a run folder (./scripts/run.sh --out DIR): its metrics and figures")
    r.add_argument(
        "--campaign",
        dest="campaigns",
        action="append",
        default=[],
        metavar="CAMPAIGN_DIR",
        help="a campaign folder (./scripts/campaign.sh FILE --out DIR); once per campaign",
    )
    r.add_argument(
        "--envelope",
        action="append",
        default=[],
        metavar="CAMPAIGN_DIR",
        help="a fault-envelope campaign folder (config/campaigns/envelope_*.yaml); once per axis: one page",
    )
    r.add_argument("--bench", metavar="BENCH_JSON", help="a bench.json (./scripts/bench.sh): the benchmark page")
    args = ap.parse_args(argv)
    if args.verb == "results":
        sys.exit(_results(args))
    try:
        text = parameters.page()
    except ConfigError as e:
        print(f"usvuav-docs: {e}", file=sys.stderr)
        sys.exit(2)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(text)
        print(f"usvuav-docs: wrote {args.out}", file=sys.stderr)
    else:
        sys.stdout.write(text)


def _results(args) -> int:
    missing = [
        p
        for p in ([Path(args.mission) / "metrics.json"] if args.mission else [])
        + [Path(c) / "campaign_report.md" for c in args.campaigns]
        + [Path(c) / "results.csv" for c in args.envelope]
        + ([Path(args.bench)] if args.bench else [])
        if not p.is_file()
    ]
    if missing:
        print(f"usvuav-docs: {missing[0]} not found: run the run or the campaign first", file=sys.stderr)
        return 2
    command = "usvuav-docs results " + " ".join(
        [args.out_dir]
        + (["--mission", args.mission] if args.mission else [])
        + [a for c in args.campaigns for a in ("--campaign", c)]
        + [a for c in args.envelope for a in ("--envelope", c)]
        + (["--bench", args.bench] if args.bench else [])
    )
    try:
        written = results.pages(
            args.out_dir, args.mission, args.campaigns, command=command, bench_json=args.bench, envelope=args.envelope
        )
    except ValueError as e:
        print(f"usvuav-docs: {e}", file=sys.stderr)
        return 2
    for p in written:
        print(f"usvuav-docs: wrote {p}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    main()
