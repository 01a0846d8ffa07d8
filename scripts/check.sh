#!/bin/bash
# Install what is missing, build, run every test; print "N passed, N failed".
# This is the test command of README.md and what .ci/run runs.
set -uo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${PAMHIL_BUILD:-$top/build}
bash "$top/scripts/install-deps.sh" || exit 1
bash "$top/scripts/build.sh" || { echo "0 passed, 1 failed (build)"; exit 1; }
meson test -C "$build" --print-errorlogs --num-processes 2 "$@"
rc=$?
python3 "$top/scripts/test-summary.py" "$build/meson-logs/testlog.json" || rc=1
exit $rc
