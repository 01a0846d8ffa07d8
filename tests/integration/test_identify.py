#!/usr/bin/env python3
"""pamsim identify on recordings of pamhild in lockstep (issue 14).

A plant whose m_M, h, zeta, k1, r and q differ from the defaults by 10 to 30 %
up or down (uniform in the size, either sign; at least 10 % so that the
defaults are a twin worth improving; seeded: the seed is printed; pass it as the
second argument to replay a run), sensor noise sigma 0.2 mm on x and 2 kPa on
p (FAULT_SENSOR_NOISE, pamhild --seed). Two excitations (pamctl excite, 20 s,
different seeds): the first is identified, the second held out.
- every parameter reported identifiable is within 3 % of the truth and
  within 3 standard errors of it;
- k1 is reported not identifiable (no excitation engages the damper);
- on the held-out recording the residual p99 of x with the identified
  parameters is at least 5x smaller than with the defaults, and that of x
  and of p is the sensor noise's (2.576 sigma, +20 %);
- a HOLD-only recording at rest reports every parameter not identifiable;
- bad recordings (a missing column, time going back, NaN, an unparsable
  cell) exit 2 with one line naming the line and the column."""
import atexit
import json
import os
import random
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from harness import PAMCTL, PAMSIM, Server, check, finish, run  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 161
seed = int(sys.argv[2]) if len(sys.argv) > 2 else random.SystemRandom().randrange(1, 2**31)
print(f"seed {seed} (replay: {sys.argv[0]} {domain} {seed})", flush=True)
rng = random.Random(seed)
DEFAULTS = {"m_M": 10.0, "h": 1000.0, "zeta": 30.0, "k1": 1300.0, "r": 0.015, "q": 49.4}
truth = {k: v * (1 + rng.choice((-1, 1)) * rng.uniform(0.1, 0.3)) for k, v in DEFAULTS.items()}
print("truth: " + ", ".join(f"{k} = {v:.6g}" for k, v in truth.items()), flush=True)
tmp = tempfile.mkdtemp(prefix="pamhil-ident-")
ctl = [PAMCTL, "--domain", str(domain), "--timeout", "30"]
servers = []  # stopped at exit, also when a command fails (SystemExit)
atexit.register(lambda: [s.stop() for s in servers if s.proc.poll() is None])

sets = []
for k, v in truth.items():
    sets += ["--set", f"plant.{k}={v:.17g}"]
srv = Server(["--mode", "lockstep", "--seed", str(seed % 1000003)] + sets, domain)
servers.append(srv)
check(srv.wait_ready(), "pamhild started in lockstep with the changed parameters")
recs = []
for n in (1, 2):
    rec = os.path.join(tmp, f"excite{n}.csv")
    r = run(ctl + ["excite", "--duration", "20", "--seed", str(seed + n), "--record", rec,
                   "--noise-position", "0.0002", "--noise-pressure", "0.002"], timeout=300)
    print(r.stdout, end="")
    recs.append(rec)
rc = srv.stop()
check(rc == 0, f"pamhild exit status {rc}")

r = run([PAMSIM, "identify", recs[0], "--validate", recs[1], "--json"], timeout=300)
res = json.loads(r.stdout)
for name, p in res["params"].items():
    t = truth[name]
    if p["identifiable"]:
        err = (p["value"] - t) / t
        check(abs(err) <= 0.03, f"{name} = {p['value']:.6g} +- {p['stderr']:.3g}: within 3 % of "
              f"{t:.6g} ({100 * err:+.3f} %)")
        check(abs(p["value"] - t) <= 3 * p["stderr"],
              f"{name}: the truth within 3 stderr ({(p['value'] - t) / p['stderr']:+.2f} stderr)")
    else:
        print(f"      {name}: not identifiable ({p.get('reason', '')})", flush=True)
check(not res["params"]["k1"]["identifiable"], "k1: not identifiable (the damper is never engaged)")
check(sum(p["identifiable"] for p in res["params"].values()) >= 3,
      "at least 3 of the 6 parameters identifiable")
v = res["validate"]
# the twin residual of x (what the rig's residual monitor and the separation
# monitor see) must shrink 5x; either channel's must come down to the sensor
# noise: p99 of |N(0, sigma)| is 2.576 sigma, 20 % allowed for the estimate
for ch, unit, sigma, need_ratio in (("x_m", "mm", 0.0002, 5.0), ("p_MPa", "kPa", 0.002, None)):
    b, a = v[f"p99_{ch}_before"], v[f"p99_{ch}_after"]
    print(f"      held-out residual p99 of {ch}: {b * 1e3:.3f} {unit} with the defaults, "
          f"{a * 1e3:.3f} {unit} identified ({b / a:.1f}x)", flush=True)
    if need_ratio:
        check(a * need_ratio <= b, f"held-out p99 of {ch}: at least {need_ratio:g}x smaller ({b / a:.1f}x)")
    check(a <= 1.2 * 2.576 * sigma, f"held-out p99 of {ch}: {a * 1e3:.3f} {unit}, the sensor noise's "
          f"({2.576 * sigma * 1e3:.3f} {unit})")

# HOLD only, at rest: nothing is excited
hold = os.path.join(tmp, "hold.csv")
srv = Server(["--mode", "lockstep", "--seed", "3", "--record", hold] + sets, domain)
servers.append(srv)
check(srv.wait_ready(), "pamhild for the HOLD-only recording")
run(ctl + ["disturb", "sensor-noise", "position", "0.0002"])
run(ctl + ["disturb", "sensor-noise", "pressure", "0.002"])
run(ctl + ["step", "2000"])
check(srv.stop() == 0, "pamhild stopped")
r = run([PAMSIM, "identify", hold, "--json"], timeout=120)
res = json.loads(r.stdout)
check(not any(p["identifiable"] for p in res["params"].values()),
      "HOLD only: no parameter identifiable (" +
      ", ".join(f"{k}: {p.get('reason', '')}" for k, p in res["params"].items()) + ")")

# bad recordings
with open(recs[0]) as f:
    lines = f.read().splitlines()
header = lines[0].split(",")


def bad(name, text, want):
    path = os.path.join(tmp, name + ".csv")
    with open(path, "w") as f:
        f.write("\n".join(text) + "\n")
    r = run([PAMSIM, "identify", path], check_rc=False)
    msg = r.stderr.strip()
    check(r.returncode == 2 and all(w in msg for w in want) and msg.count("\n") == 0,
          f"{name}: exit {r.returncode}, '{msg}'")


ix, it = header.index("x_m"), header.index("t_s")
drop = [",".join(c for i, c in enumerate(ln.split(",")) if i != ix) for ln in lines[:50]]
bad("missing-column", drop, ["line 1", "'x_m' is missing"])
back = lines[:50]
c = back[20].split(",")
c[it] = "0.0005"
back[20] = ",".join(c)
bad("time-back", back, ["line 21", f"column {it + 1} (t_s)", "time must increase"])
nan = lines[:50]
c = nan[30].split(",")
c[ix] = "nan"
nan[30] = ",".join(c)
bad("nan", nan, ["line 31", f"column {ix + 1} (x_m)", "not a finite number"])
junk = lines[:50]
c = junk[40].split(",")
c[header.index("valve_mode")] = "fill"
junk[40] = ",".join(c)
bad("unparsable", junk, ["line 41", f"column {header.index('valve_mode') + 1} (valve_mode)", "not a number"])
short = lines[:50]
short[10] = ",".join(short[10].split(",")[:5])
bad("short-row", short, ["line 11", "5 cells"])
shutil.rmtree(tmp, ignore_errors=True)
finish()
