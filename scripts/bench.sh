#!/usr/bin/env bash
# Benchmark the closed loop beside the ROS floor (numbers only, no pass/fail); writes bench.json.
# Runs python -m usvuav_sim.bench (src/usvuav_sim/usvuav_sim/bench/: one module per block).
#   ./scripts/bench.sh [--quick] [--out bench.json] [--scenario NAME] [--only floor,floor_graph,full_system,viz,single_process,cores,campaign,free_run]
# About 13 minutes on a 2-core machine (--quick: ~100 s; the free run alone, --only free_run: ~5). Other load on the machine skews the
# numbers: the table's "other load" column says how much there was.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$((120 + $$ % 100))}"  # the bench's runs use this id and the next 3
exec "${USVUAV_VENV:-$root/.venv}/bin/python" -m usvuav_sim.bench "$@"
