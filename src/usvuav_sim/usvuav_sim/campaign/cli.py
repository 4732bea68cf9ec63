"""`usvuav-campaign FILE` (behind scripts/campaign.sh): the command line of a campaign."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from usvuav_msgs_py.params import ConfigError
from usvuav_sim.campaign.dask_engine import SchedulerError
from usvuav_sim.campaign.engine import run_campaign
from usvuav_sim.campaign.spec import config_of, expand, load_campaign
from usvuav_sim.campaign.tls import check_scheduler, security_of


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(
        prog="campaign.sh",
        description="Run a usvuav campaign: a grid of parameters x schemes x seeds, in parallel, resumable.",
    )
    ap.add_argument("file", type=Path, help="campaign YAML (e.g. config/campaigns/rho_tradeoff.yaml)")
    ap.add_argument("--out", type=Path, help="output folder (default runs/campaigns/<name>)")
    ap.add_argument(
        "--jobs", type=int, help="worker processes of the local Dask cluster (default: the number of cores)"
    )
    ap.add_argument(
        "--scheduler",
        help="run on this Dask scheduler (tls://HOST:PORT with --tls-dir; tcp:// on this "
        "host only, unless --insecure) instead of a local cluster",
    )
    ap.add_argument(
        "--tls-dir",
        type=Path,
        help="the cluster's TLS folder (ca.pem, cert.pem, key.pem; made by "
        "`usvuav-tls new DIR`) for a tls:// scheduler",
    )
    ap.add_argument(
        "--insecure",
        action="store_true",
        help="allow a plain tcp:// scheduler on another host (anyone "
        "who reaches its port can run code on every worker)",
    )
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    ap.add_argument("--dry-run", action="store_true", help="validate and list the runs, run nothing")
    args = ap.parse_args(argv)
    if args.jobs is not None and args.jobs < 1:
        ap.error("--jobs must be >= 1")
    if args.scheduler is None and (args.tls_dir or args.insecure):
        print(
            f"campaign: configuration error: {'--tls-dir' if args.tls_dir else '--insecure'} needs --scheduler "
            f"(the local cluster is on 127.0.0.1 only)",
            file=sys.stderr,
        )
        sys.exit(2)
    try:
        security = None
        if args.scheduler is not None:
            check_scheduler(args.scheduler, args.tls_dir, args.insecure)
            security = security_of(args.tls_dir) if args.tls_dir else None
        if args.dry_run:
            camp = load_campaign(args.file)
            specs = expand(camp)
            for s in specs:
                config_of(camp, s)
                print(s["name"])
            print(f"campaign: {len(specs)} runs", file=sys.stderr)
            sys.exit(0)
        summary = run_campaign(args.file, args.out, args.jobs, args.quiet, args.scheduler, security)
    except ConfigError as e:
        print(f"campaign: configuration error: {e}", file=sys.stderr)
        sys.exit(2)
    except SchedulerError as e:
        print(f"campaign: {e}; nothing run", file=sys.stderr)
        sys.exit(1)
    except KeyboardInterrupt:
        sys.exit(130)
    sys.exit(1 if summary["aborted"] else 0)


if __name__ == "__main__":
    main()
