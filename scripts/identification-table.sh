#!/bin/bash
# identification-table.sh [DOMAIN] - the table "Which excitation identifies
# what" of docs/identification.md: a lockstep plant with changed parameters
# and sensor noise, recorded by pamctl excite (prbs, chirp, mixed; mixed with
# the damper always on) and by the lift-lower scenario (pamhild's recording
# from the scenario's plant reset, the same noise added offline: a plant
# reset clears the noise fault), each identified with
# --params m_M,h,zeta,d,k1,r,q. Prints the table's rows (markdown).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
B=${PAMHIL_BUILD:-$top/build}
D=${1:-165}
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$top/tests/cyclonedds-loopback.xml}
out=$(mktemp -d /tmp/pamhil-ident-table-XXXXXX)
cd "$out"
P=
trap '[ -z "$P" ] || kill $P 2>/dev/null || true' EXIT
SETS="--set plant.m_M=12 --set plant.h=1250 --set plant.zeta=24 --set plant.k1=1040 --set plant.r=0.017 --set plant.q=40"
NOISE="--noise-position 0.0002 --noise-pressure 0.002"
serve() { "$B/server/pamhild/pamhild" --mode lockstep --domain "$D" --seed 11 $SETS --quiet "$@" > srv.log 2>&1 & P=$!; sleep 1; }
ctl() { "$B/server/pamctl/pamctl" --domain "$D" --timeout 30 "$@"; }
serve
for s in prbs chirp mixed; do ctl excite --duration 20 --seed 5 --signal $s --record $s.csv $NOISE > /dev/null; done
kill $P; wait $P || true
serve --set server.damper_always_on=true
ctl excite --duration 20 --seed 5 --signal mixed --record damper.csv $NOISE > /dev/null
kill $P; wait $P || true
serve --record ll-raw.csv
ctl scenario lift-lower > /dev/null
kill $P; wait $P || true
python3 - <<'PY'
import csv, random
rows = list(csv.reader(open("ll-raw.csv")))
h = rows[0]; it = h.index("t_s"); ix = h.index("x_m"); ip = h.index("pressure_MPa_gauge")
k = [i for i in range(2, len(rows)) if float(rows[i][it]) <= float(rows[i - 1][it])][-1]
rng = random.Random(5)
with open("lift-lower.csv", "w") as f:
    w = csv.writer(f); w.writerow(h)
    for r in rows[k:]:
        r = list(r)
        r[ix] = repr(float(r[ix]) + rng.gauss(0, 0.0002)); r[ip] = repr(float(r[ip]) + rng.gauss(0, 0.002))
        w.writerow(r)
PY
for f in lift-lower prbs chirp mixed damper; do
  "$B/server/pamsim/pamsim" identify $f.csv --params m_M,h,zeta,d,k1,r,q --json > $f.json
done
python3 - <<'PY'
import json
truth = {"m_M": 12, "h": 1250, "zeta": 24, "d": 0.01, "k1": 1040, "r": 0.017, "q": 40}
print("| recording | " + " | ".join(truth) + " | RMS x before -> after |")
for f in ["lift-lower", "prbs", "chirp", "mixed", "damper"]:
    j = json.load(open(f + ".json")); cells = []
    for k in truth:
        p = j["params"][k]
        if p["fixed"]:
            cells.append("- " + ("not excited" if "excite" in p["reason"] else "not separable"))
            continue
        rel = 100 * p["stderr"] / abs(p["value"]); err = 100 * (p["value"] - truth[k]) / truth[k]
        cell = f"{rel:.3g} % ({err:+.2f} %)"
        cells.append(f"**{cell}**" if p["identifiable"] else cell + " no")
    print(f"| {f} | " + " | ".join(cells) + f" | {j['rms_x_m_before'] * 1e3:.1f} -> {j['rms_x_m_after'] * 1e3:.3f} mm |")
PY
echo "recordings in $out"
