#!/usr/bin/env python3
"""Lockstep is reproducible: the same controller schedule run twice against
two fresh pamhild processes gives identical PlantState sequences (every
field the controller sees, bit for bit) and identical server recordings
(every column but the wall-clock time)."""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from harness import Server, check, client, finish, read_csv  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 13
STEPS = 2500
tmp = tempfile.mkdtemp(prefix="pamhil-lockstep-")
runs = []
for n in (1, 2):
    rec = os.path.join(tmp, f"rec{n}.csv")
    got = os.path.join(tmp, f"states{n}.csv")
    srv = Server(["--mode", "lockstep", "--rate", "1000", "--record", rec], domain)
    check(srv.wait_ready(), f"run {n}: pamhild started in lockstep")
    client(domain, "lockstep-run", STEPS, got, timeout=300)
    rc = srv.stop()
    check(rc == 0, f"run {n}: exit status {rc}")
    runs.append((read_csv(rec), open(got).read().splitlines()))

(rec1, st1), (rec2, st2) = runs
drop = lambda rows: [{k: v for k, v in r.items() if k != "t_mono_ns"} for r in rows]  # noqa: E731
# the recording holds STEPS periods + the reset period... + the safe stop
check(len(rec1) >= STEPS, f"recording 1 has {len(rec1)} periods (>= {STEPS})")
check(drop(rec1) == drop(rec2), "the two server recordings are identical (but for wall-clock time)")
by_seq = lambda lines: {ln.split(",")[0]: ln for ln in lines}  # noqa: E731
s1, s2 = by_seq(st1), by_seq(st2)
common = set(s1) & set(s2)
check(len(common) >= 0.99 * STEPS, f"{len(common)} PlantStates received in both runs (best effort, >= 99 %)")
check(all(s1[k] == s2[k] for k in common), "received PlantStates identical, bit for bit")
lifted = max(float(r["arm_position_m"]) for r in rec1)
check(lifted > 0.5, f"the schedule really moved the arm (max X_M {lifted:.3f} m)")
finish()
