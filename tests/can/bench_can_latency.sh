#!/bin/bash
# bench_can_latency.sh - the CAN-path latency benchmark (docs/can.md,
# "Benchmarks"): boots the qemu guest of qemu-run.sh and runs
# guest/bench_latency.sh there: SYNC -> TPDO2 -> PlantState at 1 kHz with
# pamrig-emu, pamhild --mode rig and a DDS subscriber, beside cyclictest, a
# CAN echo round trip and ddsperf measured in the same guest run; prints
# p50 / p99 / max and the ratios to the baselines. Not a test.
#
# Usage: tests/can/bench_can_latency.sh [BUILD_DIR (build)] [-- qemu-run.sh options]
#   BENCH_S=3 (seconds per valve phase, 4 phases), BASE_S=5 (seconds per baseline),
#   BENCH_DECIMATION=1 (pamhild publishes every Nth PlantState),
#   BENCH_GUEST=FILE (another guest script, e.g. a modified copy)
# Needs what the suite "can" needs (qemu-run.sh says what is missing) and the
# build's pamhild, pamctl, pamrig-emu, pamcan-latency; cyclictest (rt-tests)
# and ddsperf (cyclonedds-tools) for two of the baselines.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-build}
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
case $build in /*) ;; *) build=$root/$build;; esac
for b in server/pamhild/pamhild server/pamctl/pamctl server/pamrig-emu/pamrig-emu tests/can/pamcan-latency; do
  [ -x "$build/$b" ] || { echo "bench_can_latency.sh: no $build/$b (meson compile -C $build)" >&2; exit 2; }
done
extra=()
for t in cyclictest ddsperf; do
  p=$(command -v $t || true)
  [ -n "$p" ] && extra+=(-b "$p") || echo "bench_can_latency.sh: no $t on the host: that baseline is skipped" >&2
done
log=$(mktemp "${TMPDIR:-/tmp}/bench_can_latency.XXXXXX")
trap 'rm -f "$log"' EXIT
set +e
"$here/qemu-run.sh" -q -t 600 -g "${BENCH_GUEST:-$here/guest/bench_latency.sh}" \
  -b "$build/server/pamhild/pamhild" -b "$build/server/pamctl/pamctl" -b "$build/server/pamrig-emu/pamrig-emu" \
  -b "$build/tests/can/pamcan-latency" "${extra[@]}" \
  -f "$root/tests/cyclonedds-loopback.xml:/etc/pamhil/cyclonedds-loopback.xml" \
  -f "$here/guest/rig_common.sh:/etc/pamhil/rig_common.sh" \
  -f "$here/guest/guest_common.sh:/etc/pamhil/guest_common.sh" \
  -e CYCLONEDDS_URI=file:///etc/pamhil/cyclonedds-loopback.xml \
  -e "BENCH_S=${BENCH_S:-3}" -e "BASE_S=${BASE_S:-5}" -e "BENCH_DECIMATION=${BENCH_DECIMATION:-1}" "$@" -K 2> "$log"
rc=$?
set -e
console=$(sed -n 's/^qemu-run.sh: build dir kept: //p' "$log")
tail -1 "$log" | grep -v 'build dir kept' >&2 || true
grep 'initramfs' "$log" >&2 || true
if [ -n "$console" ] && [ -f "$console/console.log" ]; then
  tr -d '\r' < "$console/console.log" | sed -n '/=== GUEST START/,/=== END/p' | grep -v '^\[ *[0-9.]*\]'
  rm -rf "$console"
fi
exit $rc
