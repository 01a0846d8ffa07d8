#!/usr/bin/env python3
"""pamhild --stimulus in lockstep: a reference with a step and a sine (with
its velocity) and an operator-force ramp, replayed by the server; the
example PID follows it. Twice, each against a fresh pamhild:
(a) the two server recordings are identical (but for the wall-clock time
    and the controller's command numbering, which starts from the wall clock);
(b) the PID follows the reference: the step is reached and held, the sine
    tracked;
(c) a DDS reader sees one Reference per period, seq = the period of the
    PlantState it goes with, t_from_s = that state's plant time, and the
    values of the file at that time (the lookup of server/core/hil_stimulus.h
    redone here);
(d) the recording's operator force is the file's at the start of each period
    (nobody writes OperatorInput here)."""
import math
import os
import signal
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from harness import BUILD, TESTCLIENT, Server, check, finish, read_csv, run  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 17
PID = os.path.join(BUILD, "examples", "pamhil-pid")
RATE = 1000.0
DT = 1.0 / RATE
DURATION = 5.0
tmp = tempfile.mkdtemp(prefix="pamhil-stimulus-")

# the profile: 0.3 m, a step to 0.8 m at 1 s (a repeated t_s), a 0.5 Hz sine of
# 0.1 m from 2.5 s to 4.5 s with its velocity; 20 N ramped in over 3.0-3.5 s,
# held, and off at 4 s; after the last row (4.5 s) the last row holds
W = 2 * math.pi * 0.5
rows = [(0.0, 0.3, 0.0, 0.0), (1.0, 0.3, 0.0, 0.0), (1.0, 0.8, 0.0, 0.0), (2.5, 0.8, 0.0, 0.0)]
for k in range(1, 201):
    t = 2.5 + k * 0.01
    force = 0.0 if t < 3.0 else min(1.0, (t - 3.0) / 0.5) * 20.0 if t < 3.995 else 0.0
    rows.append((t, 0.8 + 0.1 * math.sin(W * (t - 2.5)), 0.1 * W * math.cos(W * (t - 2.5)), force))
STIM = os.path.join(tmp, "step_sine.csv")
with open(STIM, "w") as f:
    f.write("# a step and a sine, and an operator force\n")
    f.write("t_s,reference_position_m,reference_velocity_m_s,operator_force_N\n")
    for r in rows:
        f.write(",".join(repr(v) for v in r) + "\n")
# what the server holds (%.17g reads back to the same double as repr)
T = [r[0] for r in rows]


def stimulus_at(t, col):
    """server/core/hil_stimulus.c: the rows begun by t + half a period, the
    fraction of the way to the next row clamped to [0, 1]; None before the first"""
    threshold = t + 0.5 * DT
    begun = 0
    while begun < len(rows) and T[begun] <= threshold:
        begun += 1
    if begun == 0:
        return None
    a = begun - 1
    b = begun if begun < len(rows) else a
    f = 0.0
    if b != a:
        f = min(1.0, max(0.0, (t - T[a]) / (T[b] - T[a])))
    return rows[a][col] + f * (rows[b][col] - rows[a][col])


def one_run(n):
    rec = os.path.join(tmp, f"rec{n}.csv")
    refs = os.path.join(tmp, f"refs{n}.csv")
    srv = Server(["--mode", "lockstep", "--rate", str(int(RATE)), "--stimulus", STIM, "--record", rec], domain)
    check(srv.wait_ready(), f"run {n}: pamhild started in lockstep with the stimulus")
    logger = subprocess.Popen([TESTCLIENT, "--domain", str(domain), "reference-log", refs, "300"],
                              stdout=subprocess.PIPE, text=True)
    check(logger.stdout.readline().strip() == "matched", f"run {n}: the Reference reader matched the server")
    r = run([PID, "0.6", "--domain", str(domain), "--reset", "--duration", str(DURATION), "--timeout", "30",
             "--json"], timeout=300)
    logger.send_signal(signal.SIGTERM)
    logger.wait(30)
    rc = srv.stop()
    check(rc == 0, f"run {n}: exit status {rc}")
    import json
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    return read_csv(rec), read_csv(refs), summary


runs = [one_run(1), one_run(2)]
(rec1, refs1, pid1), (rec2, refs2, pid2) = runs

# (a) identical but for the wall clock and the command numbering
IGNORED = {"t_mono_ns", "last_valve_seq", "last_operator_seq"}
drop = lambda rows_: [{k: v for k, v in r.items() if k not in IGNORED} for r in rows_]  # noqa: E731
check(len(rec1) > DURATION * RATE, f"recording 1 has {len(rec1)} periods (> {DURATION * RATE:g})")
check(drop(rec1) == drop(rec2), "the two server recordings are identical (but for t_mono_ns and command seqs)")
same = all(pid1[k] == pid2[k] for k in ("final_position_m", "rms_error_last_1s_m", "reach_time_s", "states"))
check(same, f"the PID's summaries agree: {pid1['final_position_m']} / {pid2['final_position_m']} m")
check(pid1["reference"] and pid1["reference_states"] == pid1["states"],
      f"the PID followed the Reference in all {pid1['states']} of its states")

# (c) every period's Reference, seq = its PlantState's, the file's values
by_period = {int(r["period"]): r for r in rec1}
run_rows = [r for r in rec1 if int(r["period"]) > 0]
seqs = [int(r["seq"]) for r in refs1]
check(seqs == sorted(set(seqs)), f"{len(seqs)} References, each seq once, in order")
check(len(seqs) >= len(run_rows) - 1, f"one Reference per period: {len(seqs)} for {len(run_rows)} periods")
bad = []
for r in refs1:
    st = by_period.get(int(r["seq"]))
    if st is None or st["t_s"] != r["t_from_s"]:
        bad.append(f"seq {r['seq']}: no PlantState with that period and t_s {r['t_from_s']}")
        continue
    t = float(r["t_from_s"])
    want_p, want_v = stimulus_at(t, 1), stimulus_at(t, 2)
    if abs(float(r["position_m"]) - want_p) > 1e-12 or abs(float(r["velocity_m_s"]) - want_v) > 1e-12 or \
            r["has_velocity"] != "1":
        bad.append(f"seq {r['seq']} t {t}: {r['position_m']} {r['velocity_m_s']} (file: {want_p} {want_v})")
check(not bad, f"each Reference has seq = its state's period, t_from_s = its t_s, the file's values ({bad[:3]})")
check(refs1 == refs2, "the two runs' References are identical")

# (b) the PID tracks the reference (the error of the state against the
# reference published with it)
ref_of = {int(r["seq"]): float(r["position_m"]) for r in refs1}
# plant time of the PID's run: from its plant reset (the last time t_s restarted)
reset_at = max(i for i, r in enumerate(rec1) if i == 0 or float(r["t_s"]) < float(rec1[i - 1]["t_s"]))
after = rec1[reset_at:]


def errors(t0, t1):
    return [ref_of[int(r["period"])] - float(r["arm_position_m"]) for r in after
            if t0 <= float(r["t_s"]) <= t1 and int(r["period"]) in ref_of]


held = errors(2.0, 2.5)
check(held and max(abs(e) for e in held) < 0.005,
      f"the step to 0.8 m is reached and held: worst error {max(abs(e) for e in held) * 1e3:.2f} mm in 2.0-2.5 s")
sine = errors(2.6, 4.5)
rms = math.sqrt(sum(e * e for e in sine) / len(sine))
check(rms < 0.03, f"the sine is tracked: RMS error {rms * 1e3:.1f} mm in 2.6-4.5 s (< 30 mm)")
before = errors(0.7, 1.0)
check(max(abs(e) for e in before) < 0.005, "the file's first set point 0.3 m (not the PID's own 0.6 m) is held before the step")

# (d) the force of the period that starts at t_k is the file's at t_k
t_prev = 0.0
bad = []
for r in after:
    want = stimulus_at(t_prev, 3)
    if abs(float(r["operator_force_N"]) - want) > 1e-9:
        bad.append(f"period {r['period']} (t_k {t_prev}): {r['operator_force_N']} N, file {want}")
    t_prev = float(r["t_s"])
peak = max(float(r["operator_force_N"]) for r in after)
check(not bad and abs(peak - 20.0) < 1e-9, f"the operator force is the file's at each period's start, "
      f"peak {peak:g} N ({bad[:3]})")
finish()
