#!/usr/bin/env bash
# The README's test command (scripts/test.sh) RUNS times in a row (default 3) with two CPU-bound
# processes beside it, as docs/testing.md ("Under load") describes: the suite must pass every
# time on a busy machine. Prints the commit, the machine, and per run its exit code, wall
# seconds, the load averages and pytest's last line; the logs go to $LOGS (default /tmp).
# Usage: bash scripts/test_loaded.sh [RUNS]   (extra pytest arguments: PYTEST_ARGS="-x")
set -uo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-3}
LOGS=${LOGS:-/tmp}
python3 -c 'while 1: pass' & B1=$!
python3 -c 'while 1: pass' & B2=$!
trap 'kill $B1 $B2 2>/dev/null' EXIT INT TERM
echo "commit $(git rev-parse --short HEAD 2>/dev/null || echo '?') $(date -u +%FT%TZ)," \
     "$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
failed=0
for k in $(seq 1 "$RUNS"); do
  start=$(date +%s)
  echo "run $k: start $(date -u +%T), load $(cut -d' ' -f1-3 /proc/loadavg)"
  # shellcheck disable=SC2086
  bash scripts/test.sh -q ${PYTEST_ARGS:-} > "$LOGS/meshviz_loaded_run$k.log" 2>&1
  rc=$?
  [ $rc -ne 0 ] && failed=1
  echo "run $k: exit $rc, $(( $(date +%s) - start )) s, load $(cut -d' ' -f1-3 /proc/loadavg);" \
       "$(grep -E '(passed|failed|error)' "$LOGS/meshviz_loaded_run$k.log" | tail -1)"
done
exit $failed
