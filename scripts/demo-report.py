#!/usr/bin/env python3
"""demo-report.py OUTDIR - the demo's report: the headline figures of the run
over DDS beside the offline run and the paper, the server's timing, and a
plot of both trajectories (gnuplot)."""
import csv
import json
import os
import subprocess
import sys

out = sys.argv[1]
offline = json.load(open(os.path.join(out, "offline.json")))
dds = json.load(open(os.path.join(out, "dds.json")))
status = json.load(open(os.path.join(out, "status.json")))
PAPER = {"max_arm_position_m": 1.25, "max_arm_velocity_m_s": 2.5,
         "lift_time_s": 1.4, "lower_time_s": 1.26}
NAMES = {"max_arm_position_m": "max X_M [m]", "max_arm_velocity_m_s": "max X_M' [m/s]",
         "lift_time_s": "lift time [s]", "lower_time_s": "lowering time [s]"}

print()
print(f"{'figure':20} {'paper':>8} {'pamsim':>9} {'pamhild+DDS':>12} {'DDS/pamsim':>11}")
worst = 0.0
for k, name in NAMES.items():
    a, b = offline[k], dds[k]
    rel = (b - a) / a * 100.0
    worst = max(worst, abs(rel))
    print(f"{name:20} {PAPER[k]:>8.3f} {a:>9.4f} {b:>12.4f} {rel:>+10.2f}%")
print(f"largest difference real time vs offline: {worst:.2f} % (the integration tests require <= 2 %)")
w, c = status["wake_latency_us"], status["compute_us"]
print(f"server: {status['periods']} periods at {status['rate_hz']:g} Hz, {status['overruns']} overruns, "
      f"wake latency p50 {w['p50']:.1f} / p99 {w['p99']:.1f} / max {w['max']:.1f} us, "
      f"compute p50 {c['p50']:.1f} / p99 {c['p99']:.1f} us, SCHED_FIFO {'yes' if status['rt_scheduling'] else 'NO'}")

# the server recording holds the whole run; the scenario starts at its plant reset
rows = list(csv.DictReader(open(os.path.join(out, "server-recording.csv"))))
start = 0
for i in range(1, len(rows)):
    if float(rows[i]["t_s"]) < float(rows[i - 1]["t_s"]):
        start = i
with open(os.path.join(out, "dds-lift-lower.csv"), "w") as f:
    f.write("t_s,arm_position_m,arm_velocity_m_s\n")
    for r in rows[start:]:
        f.write(f"{r['t_s']},{r['arm_position_m']},{r['arm_velocity_m_s']}\n")

png = os.path.join(out, "demo-lift-lower.png")
gp = f"""
set terminal pngcairo size 1000,700 font ',10'
set output '{png}'
set multiplot layout 2,1 title 'Figs. 4-5 (Table 5): pamhild in real time over DDS vs pamsim offline'
set grid
set ylabel 'X_M [m]'
set datafile separator ','
plot '{out}/offline-lift-lower.csv' every ::1 using 1:6 with lines lw 2 title 'pamsim (offline)', \\
     '{out}/dds-lift-lower.csv' every ::1 using 1:2 with lines dt 2 lw 2 title 'pamhild + pamctl (DDS)'
set xlabel 't [s]'
set ylabel "X_M' [m/s]"
plot '{out}/offline-lift-lower.csv' every ::1 using 1:7 with lines lw 2 title 'pamsim (offline)', \\
     '{out}/dds-lift-lower.csv' every ::1 using 1:3 with lines dt 2 lw 2 title 'pamhild + pamctl (DDS)'
unset multiplot
"""
subprocess.run(["gnuplot"], input=gp, text=True, check=True)
print(f"plot: {png}")
