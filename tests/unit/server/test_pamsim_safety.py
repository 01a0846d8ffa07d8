#!/usr/bin/env python3
"""pamsim scenario separation-triggered: the offline run through the
server's own period logic (hil_core) with the safety layer. The separation
at 3 s trips load_separation one period later at 1 kHz and 10 kHz, the
damper is engaged, and the peak stays within 10 % of what an always-on
damper gives in the same reading, for both damper readings; the lift
before it keeps the undamped lift time (within 1 %)."""
import json
import os
import subprocess
import sys

build = os.environ.get("PAMHIL_BUILD_ROOT", "build")
pamsim = os.path.join(build, "server", "pamsim", "pamsim")
failures = []


def check(cond, what):
    print(("ok    " if cond else "FAIL  ") + what, flush=True)
    if not cond:
        failures.append(what)


def run(*args):
    r = subprocess.run([pamsim] + list(args), capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
    return r


UNDAMPED_LIFT_S = 1.3288
for reading, always_on_label in (("muscle", "x'"), ("arm", "X_M'")):
    always = json.loads(run("scenario", "separation-damped", "--set", f"damper_velocity={reading}",
                            "--json").stdout)["peak_arm_velocity_after_separation_m_s"]
    for rate in (1000, 10000):
        r = run("scenario", "separation-triggered", "--set", f"damper_velocity={reading}",
                "--rate", str(rate), "--json")
        check(r.returncode == 0, f"{reading} {rate} Hz: exit 0")
        j = json.loads(r.stdout)
        for key in ("peak_arm_velocity_after_separation_m_s", "trip_cause", "detection_latency_ms",
                    "damper_engaged"):
            check(key in j, f"{reading} {rate} Hz: key {key}")
        peak = j["peak_arm_velocity_after_separation_m_s"]
        print(f"# damper on {always_on_label}, {rate} Hz: triggered peak {peak:.3f} m/s, always-on "
              f"{always:.3f} m/s, latency {j['detection_latency_ms']} ms ({j['detection_latency_periods']} periods)")
        check(j["trip_cause"] == "load_separation", f"{reading} {rate} Hz: cause {j['trip_cause']}")
        check(j["damper_engaged"] is True, f"{reading} {rate} Hz: damper engaged")
        check(j["detection_latency_periods"] == 1, f"{reading} {rate} Hz: detected within one period")
        check(peak <= 1.10 * always, f"{reading} {rate} Hz: peak {peak:.3f} <= 1.1 x always-on {always:.3f}")
        check(abs(j["lift_time_s"] - UNDAMPED_LIFT_S) / UNDAMPED_LIFT_S < 0.01,
              f"{reading} {rate} Hz: lift time {j['lift_time_s']:.4f} s = undamped {UNDAMPED_LIFT_S} s within 1 %")

human = run("scenario", "separation-triggered")
check(human.returncode == 0 and "load_separation" in human.stdout, "human-readable output names the trip")
bad = run("scenario", "separation-triggered", "--integrator", "cvode-bdf")
check(bad.returncode == 2 and "real-time integrator" in bad.stderr, "an offline integrator is refused (exit 2)")
if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all checks passed")
