#!/usr/bin/env bash
# Run the test suite (sets up .venv first).
#   ./scripts/test.sh [PYTEST_ARGS]          the whole suite: everything not marked `serial` on
#                                            pytest-xdist workers at once, then the `serial` tests
#                                            (wall-clock bounds) alone; this is what CI runs
#   ./scripts/test.sh --quick [PYTEST_ARGS]  the quick tier: every test not marked `slow` (the cores,
#                                            the nodes in-process; about a minute), for the edit-test loop
#   ./scripts/test.sh -m EXPR [PYTEST_ARGS]  your own selection, in one process
# PYTEST_ARGS go to pytest (e.g. -q, -x, tests/test_lvs.py, -k polyline). USVUAV_TEST_WORKERS sets the
# number of workers (default 3: the machine's 2 cores, and the DDS and process start-up they wait on;
# 0: no workers, one process).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
cd "$root"
py="${USVUAV_VENV:-$root/.venv}/bin/python"
workers="${USVUAV_TEST_WORKERS:-3}"
# tests that share an expensive module fixture stay on one worker (conftest: xdist_group)
parallel=(-n "$workers" --dist loadgroup)
[ "$workers" = 0 ] && parallel=(-p no:xdist)
if [ "${1:-}" = "--quick" ]; then
  shift
  exec "$py" -m pytest "${parallel[@]}" -m "not slow and not serial" "$@"
fi
for a in "$@"; do
  if [ "$a" = "-m" ] || [[ "$a" == -m?* ]]; then
    exec "$py" -m pytest "$@"
  fi
done
rc=0
"$py" -m pytest "${parallel[@]}" -m "not serial" "$@" || rc=$?
[ "$rc" = 2 ] && exit 2  # interrupted (Ctrl-C) or a usage error: no second phase
rc2=0
"$py" -m pytest -m serial "$@" -p no:xdist || rc2=$?
# exit 5 (no tests collected) only when neither phase found any
if [ "$rc" = 5 ] && [ "$rc2" = 5 ]; then exit 5; fi
[ "$rc" = 5 ] && rc=0
[ "$rc2" = 5 ] && rc2=0
[ "$rc" != 0 ] && exit "$rc"
exit "$rc2"
