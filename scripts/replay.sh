#!/usr/bin/env bash
# Replay a run's bag onto ROS topics with its recorded timing (like `ros2 bag play`).
#   ./scripts/replay.sh runs/<run>/bag [--rate R] [--loop] [--topics T ...] [--start-offset S]
#                       [--wait-for-subscriber [TOPIC]] [--timeout S] [--quiet]
# Publishes on $ROS_DOMAIN_ID (default 0); start viewers (usvuav-topic, Foxglove bridge) on the same id.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
exec "${USVUAV_VENV:-$root/.venv}/bin/python" -m usvuav_sim.bag.replay "$@"
