#!/usr/bin/env bash
# Run a campaign: a grid of parameters x schemes x seeds, in parallel, resumable.
#   ./scripts/campaign.sh FILE [--out DIR] [--jobs N] [--scheduler tls://HOST:PORT --tls-dir DIR] [--quiet] [--dry-run]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
exec "${USVUAV_VENV:-$root/.venv}/bin/python" -m usvuav_sim.campaign "$@"
