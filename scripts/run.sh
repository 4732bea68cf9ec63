#!/usr/bin/env bash
# Run a scenario: every node in its own process, recorded to an MCAP bag.
#   ./scripts/run.sh [--scenario NAME|FILE] [--out DIR] [--seed N] [--check]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
exec "${USVUAV_VENV:-$root/.venv}/bin/python" -m usvuav_sim.run.launcher "$@"
