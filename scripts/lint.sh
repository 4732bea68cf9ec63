#!/usr/bin/env bash
# ruff's checks and its formatter's check over the code (ruff.toml); --fix fixes and formats instead.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
cd "$root"
ruff="${USVUAV_VENV:-$root/.venv}/bin/ruff"
paths=(src tests scripts examples)
if [ "${1:-}" = "--fix" ]; then
  "$ruff" check --fix "${paths[@]}"
  exec "$ruff" format "${paths[@]}"
fi
"$ruff" check "${paths[@]}"
exec "$ruff" format --check "${paths[@]}"
