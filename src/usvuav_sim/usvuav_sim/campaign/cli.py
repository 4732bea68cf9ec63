"""`usvuav-campaign FILE` (behind scripts/campaign.sh): the command line of a campaign."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from usvuav_msgs_py.params import ConfigError

from usvuav_sim.campaign.engine import run_campaign
from usvuav_sim.campaign.spec import config_of, expand, load_campaign


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(prog="campaign.sh", description="Run a usvuav campaign: a grid of parameters x "
                                 "schemes x seeds, in parallel, resumable.")
    ap.add_argument("file", type=Path, help="campaign YAML (e.g. config/campaigns/rho_tradeoff.yaml)")
    ap.add_argument("--out", type=Path, help="output folder (default runs/campaigns/<name>)")
    ap.add_argument("--jobs", type=int, help="worker processes of the local Dask cluster (default: the number of cores)")
    ap.add_argument("--scheduler", help="run on this Dask scheduler (tcp://HOST:PORT) instead of a local cluster")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    ap.add_argument("--dry-run", action="store_true", help="validate and list the runs, run nothing")
    args = ap.parse_args(argv)
    if args.jobs is not None and args.jobs < 1:
        ap.error("--jobs must be >= 1")
    try:
        if args.dry_run:
            camp = load_campaign(args.file)
            specs = expand(camp)
            for s in specs:
                config_of(camp, s)
                print(s["name"])
            print(f"campaign: {len(specs)} runs", file=sys.stderr)
            sys.exit(0)
        summary = run_campaign(args.file, args.out, args.jobs, args.quiet, args.scheduler)
    except ConfigError as e:
        print(f"campaign: configuration error: {e}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:
        sys.exit(130)
    sys.exit(1 if summary["aborted"] else 0)


if __name__ == "__main__":
    main()
