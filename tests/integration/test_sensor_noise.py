#!/usr/bin/env python3
"""The seeded sensor-noise fault in lockstep: pamctl disturb sensor-noise on
both channels from plant time 0.5 s and a clear at 2.5 s, the example PID at
0.6 m for 3 s; three runs against fresh servers, --seed 7, 7 and 8.
- the same seed gives identical recordings (but for the wall-clock time and
  the controller's command numbering), a different seed a different one;
- the noise (measured minus true x and p in the recording) is there exactly
  while the fault's bit is set, from the period that starts at 0.5 s to the
  one before 2.5 s, and its mean and sigma are those asked for (within
  statistical bounds: N of about 2000 draws), the two channels uncorrelated;
- before and after it the measurement is the plant's own, bit for bit."""
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from harness import BUILD, PAMCTL, Server, check, finish, read_csv, run  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 18
PID = os.path.join(BUILD, "examples", "pamhil-pid")
SIGMA_X_M = 0.0005        # 0.5 mm on the contraction x
SIGMA_P_MPA = 0.002       # 2 kPa on the pressure
NOISE_BIT = 1 << 7        # FAULT_SENSOR_NOISE
tmp = tempfile.mkdtemp(prefix="pamhil-noise-")


def one_run(n, seed):
    rec = os.path.join(tmp, f"rec{n}.csv")
    srv = Server(["--mode", "lockstep", "--seed", str(seed), "--record", rec], domain)
    check(srv.wait_ready(), f"run {n}: pamhild started in lockstep, seed {seed}")
    ctl = [PAMCTL, "--domain", str(domain)]
    run(ctl + ["disturb", "sensor-noise", "position", str(SIGMA_X_M), "--at", "0.5"])
    run(ctl + ["disturb", "sensor-noise", "pressure", str(SIGMA_P_MPA), "--at", "0.5"])
    run(ctl + ["disturb", "clear", "--at", "2.5"])
    # no --reset: it would clear the faults that wait for their plant time
    run([PID, "0.6", "--domain", str(domain), "--duration", "3", "--timeout", "30"], timeout=300)
    rc = srv.stop()
    check(rc == 0, f"run {n}: exit status {rc}")
    return read_csv(rec)


recs = [one_run(1, 7), one_run(2, 7), one_run(3, 8)]
IGNORED = {"t_mono_ns", "last_valve_seq", "last_operator_seq"}
drop = lambda rows: [{k: v for k, v in r.items() if k not in IGNORED} for r in rows]  # noqa: E731
check(len(recs[0]) > 3000, f"{len(recs[0])} periods recorded")
check(drop(recs[0]) == drop(recs[1]), "seed 7 twice: the recordings are identical (but for t_mono_ns, command seqs)")
check(drop(recs[0]) != drop(recs[2]), "seed 8: the recording differs")


def stats(v):
    m = sum(v) / len(v)
    return m, math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))


for n, rec in ((1, recs[0]), (3, recs[2])):
    noisy = [r for r in rec if int(r["faults"]) & NOISE_BIT]
    quiet = [r for r in rec if not int(r["faults"]) & NOISE_BIT]
    t_on = [float(r["t_s"]) for r in noisy]
    # a sample is the state at the end of its period: the first noisy one ends
    # the period that starts at 0.5 s, the last one the period before 2.5 s
    check(noisy and abs(min(t_on) - 0.501) < 1e-6 and abs(max(t_on) - 2.5) < 1e-6,
          f"run {n}: the noise bit is set in {len(noisy)} periods, t {min(t_on):.4f} .. {max(t_on):.4f} s")
    check(all(r["x_m"] == r["true_x_m"] and r["pressure_MPa_gauge"] == r["true_pressure_MPa_gauge"]
              for r in quiet), f"run {n}: without the fault x and p are the plant's own, bit for bit")
    ex = [float(r["x_m"]) - float(r["true_x_m"]) for r in noisy]
    ep = [float(r["pressure_MPa_gauge"]) - float(r["true_pressure_MPa_gauge"]) for r in noisy]
    for name, e, sigma in (("position", ex, SIGMA_X_M), ("pressure", ep, SIGMA_P_MPA)):
        m, s = stats(e)
        # mean: 4 standard errors; sigma: its standard error is sigma / sqrt(2 N), 10 % is > 6 of them
        check(abs(m) < 4 * sigma / math.sqrt(len(e)) and abs(s / sigma - 1) < 0.10,
              f"run {n}: {name} noise mean {m:.3g}, sigma {s:.4g} (asked {sigma:g}), {len(e)} draws")
    mx, sx = stats(ex)
    mp, sp = stats(ep)
    corr = sum((a - mx) * (b - mp) for a, b in zip(ex, ep)) / ((len(ex) - 1) * sx * sp)
    check(abs(corr) < 6 / math.sqrt(len(ex)), f"run {n}: the channels are uncorrelated (r = {corr:.3f})")
    check(all(r["safety_state"] == "0" for r in rec), f"run {n}: no trip")
finish()
