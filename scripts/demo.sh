#!/bin/bash
# The main job (README's first command): install what is missing, build, then
# run pamhild in sim mode (SCHED_FIFO, 1 kHz) with the demo controller
# (`pamctl scenario lift-lower`, the paper's command sequence played over DDS
# as an external controller would), print its headline figures next to the
# offline ones (`pamsim`) and the paper's, plot both, and reproduce the rest
# of the paper offline (`pamsim paper`). Output goes to ./out (or $PAMHIL_OUT).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${PAMHIL_BUILD:-$top/build}
out=${PAMHIL_OUT:-$top/out}
domain=${PAMHIL_DOMAIN:-42}

bash "$top/scripts/install-deps.sh"
bash "$top/scripts/build.sh" >/dev/null
mkdir -p "$out"
# Cyclone DDS on loopback only: its default config multicasts out of the machine
export CYCLONEDDS_URI="file://$top/tests/cyclonedds-loopback.xml"

pamsim=$build/server/pamsim/pamsim
pamctl=$build/server/pamctl/pamctl

echo "== offline: pamsim scenario lift-lower (Table 5, fill at 0 s, exhaust at 4 s)"
"$pamsim" scenario lift-lower --json --csv "$out/offline-lift-lower.csv" > "$out/offline.json"

echo "== real time: pamhild (sim, 1 kHz) + pamctl scenario lift-lower over DDS (domain $domain)"
"$build/server/pamhild/pamhild" --domain "$domain" --mode sim --rate 1000 \
	--record "$out/server-recording.csv" 2> "$out/pamhild.log" &
server=$!
trap 'kill -TERM $server 2>/dev/null || true' EXIT
"$pamctl" --domain "$domain" --timeout 20 scenario lift-lower --json > "$out/dds.json"
"$pamctl" --domain "$domain" status --json > "$out/status.json"
kill -TERM "$server"
wait "$server"
trap - EXIT
tail -1 "$out/pamhild.log"

python3 "$top/scripts/demo-report.py" "$out"

echo "== offline: every figure and table of the paper (pamsim paper)"
"$pamsim" paper --outdir "$out/paper"
