#!/usr/bin/env python3
"""test_pamsim_cli.py - pamsim's command line: the interface of issue 2
(scenario JSON keys, force / equilibrium / fit tables, params, paper with its
plots) and every kind of bad input exiting 2 with one line naming the fault.
usage: test_pamsim_cli.py PATH/TO/pamsim"""
import json
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile

PAMSIM = sys.argv[1]
failures = []


def run(args, stdin=None):
    p = subprocess.run([PAMSIM] + args, input=stdin, capture_output=True, text=True,
                       timeout=60)
    return p.returncode, p.stdout, p.stderr


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def bad(args, needle, stdin=None):
    rc, out, err = run(args, stdin)
    lines = err.strip().splitlines()
    ok = rc == 2 and len(lines) == 1 and lines[0].startswith("pamsim: ") and needle in lines[0]
    print("bad input %-60s -> %d %s" % (" ".join(args)[:60], rc, err.strip()))
    check(ok, "pamsim %s: want exit 2 and one line with %r, got %d %r" % (args, needle, rc, err))


def close(got, want, rel, what):
    check(abs(got - want) <= rel * abs(want), "%s = %g, want %g (+-%g %%)" % (what, got, want, 100 * rel))


tmp = tempfile.mkdtemp(prefix="pamsim-test-")

# ---- bad input: exit 2, one clear line ----
bad([], "command is missing")
bad(["frobnicate"], "unknown command 'frobnicate'")
bad(["scenario", "nope"], "unknown scenario 'nope'")
bad(["scenario"], "NAME is missing")
bad(["scenario", "lift-lower", "--set", "m=-1"], "m = -1 kg: must be in [0, 10000] kg")
bad(["scenario", "lift-lower", "--set", "alpha0=60"], "alpha0 = 60 deg: must be in (0, 54.7) deg")
bad(["scenario", "lift-lower", "--set", "L0=0"], "L0 = 0 m: must be in (0, 100] m")
bad(["scenario", "lift-lower", "--set", "p_S=-0.1"], "p_S = -0.1 MPa gauge")
bad(["scenario", "lift-lower", "--set", "K=abc"], "K = 'abc': not a number")
bad(["scenario", "lift-lower", "--set", "bogus=1"], "unknown parameter 'bogus'")
bad(["scenario", "lift-lower", "--set", "m"], "expected NAME=VALUE")
bad(["scenario", "lift-lower", "--set", "inertia=heavy"], "inertia = 'heavy'")
bad(["scenario", "lift-lower", "--rate", "5"], "--rate 5: must be in [10, 100000] Hz")
bad(["scenario", "lift-lower", "--rate", "fast"], "--rate 'fast': not a number")
bad(["scenario", "lift-lower", "--bogus"], "unknown option '--bogus'")
bad(["scenario", "lift-lower", "--csv"], "needs a value")
bad(["scenario", "lift-lower", "--integrator", "euler"], "--integrator 'euler'")
bad(["force", "--muscle", "DMSP-99", "--length", "0.3"], "muscle 'DMSP-99': unknown", "0,0.1\n")
bad(["force", "--length", "0.3"], "--muscle DMSP-10|DMSP-20|DMSP-40 is required", "")
bad(["force", "--muscle", "DMSP-20"], "--length L0 (m) is required", "")
bad(["force", "--muscle", "DMSP-20", "--length", "-1"], "--length -1: must be in")
bad(["force", "--muscle", "DMSP-20", "--length", "0.3", "--alpha0", "60"], "--alpha0 60")
bad(["force", "--muscle", "DMSP-20", "--length", "0.3"], "stdin line 3: expected contraction_m,pressure_MPa",
    "contraction_m,pressure_MPa\n0,0.1\n0.01;0.2\n")
bad(["force", "--muscle", "DMSP-20", "--length", "0.3"], "stdin line 2: expected", "0,0.1\n0.01,0.2,5\n")
bad(["force", "--muscle", "DMSP-20", "--length", "0.3"], "stdin line 1: expected", "0,nan\n")
bad(["force", "--muscle", "DMSP-20", "--length", "0.3"], "stdin line 2: contraction 0.2 m: must be in [0, 0.075] m",
    "0,0.1\n0.2,0.1\n")
bad(["force", "--muscle", "DMSP-20", "--length", "0.3"], "stdin line 1: pressure -1 MPa", "0,-1\n")
bad(["equilibrium", "--muscle", "DMSP-10", "--length", "0.4", "--load", "2.5", "--pressures", "0,x"],
    "--pressures 'x': not a number")
bad(["equilibrium", "--muscle", "DMSP-10", "--length", "0.4", "--pressures", "0.1"], "--load KG is required")
bad(["equilibrium", "--muscle", "DMSP-10", "--length", "0.4", "--load", "-3", "--pressures", "0.1"],
    "--load -3: must be in [0, 10000] kg")
bad(["fit", "--muscle", "DMSP-20", "--length", "0.3"], "data.csv is missing")
bad(["fit", "--muscle", "DMSP-20", "--length", "0.3", os.path.join(tmp, "none.csv")], "cannot read")
malformed = os.path.join(tmp, "malformed.csv")
with open(malformed, "w") as f:
    f.write("contraction_m,pressure_MPa,force_N\n0,0.1,100\n0.01,0.2\n")
bad(["fit", "--muscle", "DMSP-20", "--length", "0.3", malformed], "malformed.csv line 3: expected")
bad(["params", "extra"], "unexpected argument 'extra'")

# ---- scenario JSON ----
KEYS = ["max_arm_position_m", "max_arm_velocity_m_s", "lift_time_s", "lower_time_s",
        "peak_arm_velocity_after_separation_m_s"]
rc, out, err = run(["scenario", "lift-lower", "--json"])
check(rc == 0, "lift-lower --json exit %d %s" % (rc, err))
j = json.loads(out)
check(list(j.keys()) == KEYS, "lift-lower keys %s" % list(j.keys()))
close(j["max_arm_position_m"], 1.201, 0.02, "max_arm_position_m")
close(j["max_arm_velocity_m_s"], 2.475, 0.02, "max_arm_velocity_m_s")
close(j["lift_time_s"], 1.329, 0.02, "lift_time_s")
close(j["lower_time_s"], 1.128, 0.02, "lower_time_s")
check(j["peak_arm_velocity_after_separation_m_s"] is None, "no separation -> null")

rc, out, err = run(["scenario", "separation", "--json"])
j = json.loads(out)
check(list(j.keys()) == KEYS, "separation keys")
close(j["peak_arm_velocity_after_separation_m_s"], 5.905, 0.02, "separation peak")
rc, out, err = run(["scenario", "separation-damped", "--json"])
close(json.loads(out)["peak_arm_velocity_after_separation_m_s"], 3.52, 0.02, "damped on x'")
rc, out, err = run(["scenario", "separation-damped", "--json", "--set", "damper_velocity=arm"])
close(json.loads(out)["peak_arm_velocity_after_separation_m_s"], 0.98, 0.02, "damped on X_M'")
# a user k1 overrides the scenario's
rc, out, err = run(["scenario", "separation-damped", "--json", "--set", "k1=12700"])
close(json.loads(out)["peak_arm_velocity_after_separation_m_s"], 1.5, 0.05, "k1 12700 on x'")
for opt in (["inertia=printed"], ["inertia=lever"], ["gas_index=1.4"], ["m=20", "K=4"]):
    args = ["scenario", "lift-lower", "--json"]
    for o in opt:
        args += ["--set", o]
    rc, out, err = run(args)
    check(rc == 0 and math.isfinite(json.loads(out)["max_arm_position_m"]), "option %s runs" % opt)
rc, out, err = run(["scenario", "lift-lower", "--json", "--rate", "10000"])
close(json.loads(out)["lift_time_s"], 1.329, 0.02, "lift time at 10 kHz")
rc, out, err = run(["scenario", "lift-lower", "--json", "--integrator", "erk-adaptive", "--rtol", "1e-8",
                    "--verbose"])
check(rc == 0 and "Current time" in err, "--verbose prints SUNDIALS statistics")
close(json.loads(out)["max_arm_position_m"], 1.201, 0.02, "adaptive ERK")

rc, out, err = run(["scenario", "operator-force", "--json"])
j = json.loads(out)
check(list(j.keys()) == ["fig8_correctable_range_mm", "fig9_correctable_range_pct",
                         "fig10_correctable_range_pct"], "operator-force keys %s" % list(j.keys()))
lo, hi = j["fig8_correctable_range_mm"]["L0_3.0_m"]
check(abs(lo + 17.8) <= 1 and abs(hi - 18.5) <= 1, "Fig. 8 L0 3.0 m range %s %s" % (lo, hi))
lo, hi = j["fig9_correctable_range_pct"]["p_0.2_MPa"]
check(abs(lo + 0.74) <= 0.05 and abs(hi - 0.77) <= 0.05, "Fig. 9 range %s %s" % (lo, hi))
rc, out, err = run(["scenario", "table6", "--json"])
j = json.loads(out)
check(j["table6_points"] == 21 and j["table6_rms_mm"] <= 2.0, "table6 %s" % j)

# ---- CSV and plot ----
csv = os.path.join(tmp, "ll.csv")
png = os.path.join(tmp, "ll.png")
rc, out, err = run(["scenario", "lift-lower", "--csv", csv, "--plot", png])
check(rc == 0, "lift-lower --csv --plot: %d %s" % (rc, err))
with open(csv) as f:
    rows = f.read().splitlines()
check(rows[0].startswith("t_s,x_m,v_m_s,p_gauge_MPa,force_N,arm_position_m"), "csv header")
check(len(rows) == 6002, "6001 samples at 1 kHz over 6 s: %d rows" % len(rows))
with open(png, "rb") as f:
    check(f.read(8) == b"\x89PNG\r\n\x1a\n", "PNG written")

# ---- force / equilibrium / fit ----
rc, out, err = run(["force", "--muscle", "DMSP-20", "--length", "0.3"],
                   "contraction_m,pressure_MPa\n0,0.6\n# comment\n\n0.03,0.4\n")
lines = out.strip().splitlines()
check(rc == 0 and lines[0] == "contraction_m,pressure_MPa,force_N" and len(lines) == 3, "force output %r" % out)
a0 = math.radians(25)
cone = math.pi * 0.02 ** 2 / 4 * 0.6e6 * (3 * math.cos(a0) ** 2 - 1) / math.sin(a0) ** 2
close(float(lines[1].split(",")[2]), cone, 1e-6, "force at rest = cone force")

rc, out, err = run(["equilibrium", "--muscle", "DMSP-10", "--length", "0.4", "--load", "2.5",
                    "--pressures", "0,0.1,0.2,0.3,0.4,0.5,0.6,0.7"])
lines = out.strip().splitlines()
check(rc == 0 and lines[0] == "pressure_MPa,contraction_mm" and len(lines) == 9, "equilibrium %r" % out)
paper = [0, 8.1, 22.3, 38.1, 52.4, 66.5, 77.3, 85.2]
got = [float(l.split(",")[1]) for l in lines[1:]]
check(all(abs(g - p) < 5.0 for g, p in zip(got, paper)), "equilibrium vs Table 6 %s" % got)

# a force map from known r, q, alpha0 plus noise: fit gives them back
grid = "".join("%g,%g\n" % (0.075 * i / 10, 0.1 * k) for i in range(11) for k in range(1, 7))
rc, out, err = run(["force", "--muscle", "DMSP-20", "--length", "0.3", "--r", "0.0074", "--q", "1300",
                    "--alpha0", "23.5"], grid)
rng = random.Random(7)
data = os.path.join(tmp, "map.csv")
with open(data, "w") as f:
    f.write("contraction_m,pressure_MPa,force_N\n")
    for l in out.strip().splitlines()[1:]:
        x, p, F = map(float, l.split(","))
        if F > 0:
            f.write("%g,%g,%.6g\n" % (x, p, F + rng.gauss(0, 2.0)))
rc, out, err = run(["fit", "--muscle", "DMSP-20", "--length", "0.3", "--fit-alpha0", "--json", data])
check(rc == 0, "fit exit %d %s" % (rc, err))
j = json.loads(out)
check(list(j.keys()) == ["r_m", "q_N_per_m", "alpha0_deg", "rms_N", "max_residual_N", "active_bounds"],
      "fit keys %s" % list(j))
check(j["active_bounds"] == [], "no bound active on a map of a valid muscle: %s" % j["active_bounds"])
close(j["r_m"], 0.0074, 0.03, "fitted r")
close(j["q_N_per_m"], 1300, 0.1, "fitted q")
close(j["alpha0_deg"], 23.5, 0.005, "fitted alpha0")
check(1.0 < j["rms_N"] < 3.0, "rms near the noise: %g" % j["rms_N"])
rc, out, err = run(["fit", "--muscle", "DMSP-20", "--length", "0.3", data])
check(rc == 0 and "alpha0 = 25 deg (fixed)" in out, "fit text output %r" % out)

# a map whose unconstrained optimum has r < 0 (r = 0 plus a force growing with
# the pressure): the fit stays in r >= 0, says so, and its output is a valid
# input of the same tool
rc, out, err = run(["force", "--muscle", "DMSP-10", "--length", "0.25", "--r", "0", "--q", "2300"],
                   "".join("%g,%g\n" % (0.0625 * i / 10, 0.1 * k) for i in range(11) for k in range(1, 9)))
neg = os.path.join(tmp, "map-negative-r.csv")
with open(neg, "w") as f:
    f.write("contraction_m,pressure_MPa,force_N\n")
    for l in out.strip().splitlines()[1:]:
        x, p, F = map(float, l.split(","))
        F += 60.0 * p  # N per MPa: what a negative r would add
        if F > 0:
            f.write("%g,%g,%.6g\n" % (x, p, F))
for extra in (["--fit-alpha0"], []):
    rc, out, err = run(["fit", "--muscle", "DMSP-10", "--length", "0.25", "--json", neg] + extra)
    check(rc == 0, "fit (negative-r map) exit %d %s" % (rc, err))
    j = json.loads(out)
    check(j["r_m"] >= 0.0 and "r_m >= 0" in j["active_bounds"],
          "negative-r map %s: r_m %g, active bounds %s" % (extra, j["r_m"], j["active_bounds"]))
    rc, out, err = run(["force", "--muscle", "DMSP-10", "--length", "0.25", "--r", repr(j["r_m"]),
                        "--q", repr(j["q_N_per_m"]), "--alpha0", repr(j["alpha0_deg"])], "0.01,0.3\n")
    check(rc == 0, "the fit's output is a valid input of pamsim force: %s" % err)
rc, out, err = run(["fit", "--muscle", "DMSP-10", "--length", "0.25", neg])
check(rc == 0 and "bound active: r_m >= 0" in out, "fit text output names the active bound %r" % out)

# ---- params / paper ----
rc, out, err = run(["params"])
for name in ["m_M", "alpha0", "p_S", "p_A", "gas_index (n)", "inertia", "damper_velocity", "muscle"]:
    check(name in out, "params lists %s" % name)
outdir = os.path.join(tmp, "paper")
rc, out, err = run(["paper", "--outdir", outdir])
check(rc == 0, "paper exit %d %s" % (rc, err))
for needle in ["| max X_M (Fig. 4)", "1.25 m", "1.201 m", "5.905 m/s", "RMS 1.49 mm", "-0.74..+0.77 %"]:
    check(needle in out, "paper table shows %r" % needle)
for name in ["fig2a", "fig4", "fig5", "fig6", "fig8", "fig9", "fig10", "table6"]:
    path = os.path.join(outdir, name + ".png")
    check(os.path.exists(path) and os.path.getsize(path) > 1000, "paper wrote %s" % path)

shutil.rmtree(tmp, ignore_errors=True)
print("%d failures" % len(failures))
sys.exit(1 if failures else 0)
