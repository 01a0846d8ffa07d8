#!/usr/bin/env python3
"""The safety layer in pamhild over DDS (issue 4).

1. A separation injected at 3 s during a lift (Table 5) through `pamctl
   scenario separation`: a SafetyEvent with cause load_separation, the damper
   engaged, and a peak arm velocity after it within 10 % of the always-on
   damper in the same reading, for both damper readings (x' and X_M'); the
   figures agree with `pamsim scenario separation-triggered` within 5 %;
   detection latency in periods and ms at 1 kHz (real time) and 10 kHz
   (lockstep, so a loaded machine cannot make periods late).
2. The same lift without a separation keeps the undamped lift time (within
   1 %); an always-on damper slows it (reported).
3. The controller killed mid-run: a watchdog trip within its deadline plus
   two periods, the safe valve (HOLD) applied, a restarted controller's
   commands refused until `pamctl safety reset`, then applied again."""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from harness import BUILD, PAMCTL, PAMSIM, Server, check, finish, read_csv, run  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 16
PID = os.path.join(BUILD, "examples", "pamhil-pid")
tmp = tempfile.mkdtemp(prefix="pamhil-safety-")
UNDAMPED_LIFT_S = 1.3288


def pamctl(*args, timeout=240):
    r = run([PAMCTL, "--domain", str(domain), "--timeout", "20"] + [str(a) for a in args], timeout)
    lines = [ln for ln in r.stdout.splitlines() if ln.strip()]
    return json.loads(lines[-1]) if lines and lines[-1].startswith("{") else r.stdout


def pamsim(*args):
    return json.loads(run([PAMSIM] + [str(a) for a in args]).stdout)


def rel(a, b):
    return abs(a - b) / abs(b)


# 1. separation, both readings
for reading, mode, rate in (("muscle", "sim", 1000), ("arm", "sim", 1000),
                            ("muscle", "lockstep", 10000), ("arm", "lockstep", 10000)):
    tag = f"damper on {'x' if reading == 'muscle' else 'X_M'}', {mode} {rate} Hz"
    always = pamsim("scenario", "separation-damped", "--set", f"damper_velocity={reading}", "--rate", rate,
                    "--json")["peak_arm_velocity_after_separation_m_s"]
    offline = pamsim("scenario", "separation-triggered", "--set", f"damper_velocity={reading}", "--rate", rate,
                     "--json")
    rec = os.path.join(tmp, f"sep-{reading}-{mode}.csv")
    srv = Server(["--mode", mode, "--rate", str(rate), "--set", f"plant.damper_velocity={reading}",
                  "--set", "safety.watchdog_timeout_s=0.5", "--record", rec], domain)
    if not check(srv.wait_ready(), f"{tag}: pamhild started"):
        continue
    got = pamctl("scenario", "separation", "--json")
    sf = pamctl("safety", "status", "--json")
    rc = srv.stop()
    check(rc == 0, f"{tag}: exit status {rc}")
    peak = got["peak_arm_velocity_after_separation_m_s"]
    lat_ms = got["detection_latency_ms"]
    print(f"# {tag}: peak {peak:.3f} m/s (always-on {always:.3f}, offline triggered "
          f"{offline['peak_arm_velocity_after_separation_m_s']:.3f}), detection {lat_ms} ms = "
          f"{lat_ms * rate / 1000:.2g} periods", flush=True)
    check(got["trip_cause"] == "load_separation", f"{tag}: trip cause {got['trip_cause']}")
    ev = sf.get("last_event") or {}
    check(sf["state"] == "tripped" and ev.get("cause") == "load_separation",
          f"{tag}: SafetyEvent {ev.get('from')} -> {ev.get('to')} cause {ev.get('cause')}")
    check(ev.get("damper") is True and ev.get("valve_hold") is True, f"{tag}: the trip engaged damper + HOLD")
    check(ev.get("faults", 0) & 1 and ev.get("fault_time_s") is not None,
          f"{tag}: the SafetyEvent names the injected separation (faults {ev.get('faults')}, "
          f"at {ev.get('fault_time_s')} s)")
    rows = read_csv(rec)
    first_fault = next(i for i, r in enumerate(rows) if int(r["faults"]) & 1)
    first_trip = next(i for i, r in enumerate(rows) if r["safety_state"] == "1")
    check(first_trip - first_fault == 1 and rows[first_trip]["safety_cause"] == "2",
          f"{tag}: recording: fault from period {rows[first_fault]['period']} (t {rows[first_fault]['t_s']} s), "
          f"load_separation trip in the next ({rows[first_trip]['period']})")
    check(abs(float(rows[first_fault]["t_s"]) - 1.0 / rate - ev["fault_time_s"]) < 1e-9,
          f"{tag}: the event's fault time is the recording's")
    check(got["damper_engaged"] is True, f"{tag}: PlantState shows the damper engaged")
    check(peak <= 1.10 * always, f"{tag}: peak {peak:.3f} <= 1.1 x always-on {always:.3f}")
    check(rel(peak, offline["peak_arm_velocity_after_separation_m_s"]) <= 0.05,
          f"{tag}: peak within 5 % of pamsim separation-triggered")
    periods = lat_ms * rate / 1000.0
    if mode == "lockstep":
        check(abs(periods - 1.0) < 1e-6, f"{tag}: detected in exactly one period ({lat_ms} ms)")
    else:
        check(0 < periods <= 2.0 + 1e-6, f"{tag}: detected within two periods ({lat_ms} ms)")

# 2. lift without separation: safety on, no trip, undamped lift time; always-on damper slower
for extra, label in (([], "safety layer on"), (["--set", "server.damper_always_on=true"], "always-on damper x'"),
                     (["--set", "server.damper_always_on=true", "--set", "plant.damper_velocity=arm"],
                      "always-on damper X_M'")):
    srv = Server(["--mode", "lockstep", "--rate", "1000"] + extra, domain)
    if not check(srv.wait_ready(), f"lift-lower ({label}): pamhild started"):
        continue
    got = pamctl("scenario", "lift-lower", "--json")
    sf = pamctl("safety", "status", "--json")
    srv.stop()
    lift = got["lift_time_s"]
    print(f"# lift-lower, {label}: lift time {lift:.4f} s ({(lift / UNDAMPED_LIFT_S - 1) * 100:+.1f} % vs "
          f"undamped), max X_M' {got['max_arm_velocity_m_s']:.3f} m/s", flush=True)
    if not extra:
        check(rel(lift, UNDAMPED_LIFT_S) <= 0.01, f"{label}: lift time {lift:.4f} s = undamped within 1 %")
        check(sf["state"] == "normal" and sf["trips"] == 0, f"{label}: no trip on the normal cycle")
    else:
        check(lift > UNDAMPED_LIFT_S * 1.005, f"{label}: the always-on damper slows the lift ({lift:.4f} s)")

# 3. the controller killed mid-run
rec = os.path.join(tmp, "watchdog.csv")
# 0.3 s: on a loaded two-core machine a normal-priority DDS path can pause for
# 100 ms now and then; the controller runs SCHED_FIFO for the same reason
timeout_s = 0.3
srv = Server(["--rate", "1000", "--record", rec, "--set", f"safety.watchdog_timeout_s={timeout_s}"], domain)
check(srv.wait_ready(), "watchdog: pamhild started")
PID_CMD = [PID, "0.8", "--domain", str(domain), "--duration", "60", "--priority", "20"]
ctl = subprocess.Popen(PID_CMD, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
time.sleep(4.0)
ctl.send_signal(signal.SIGKILL)
ctl.wait()
time.sleep(1.0)
before = pamctl("status", "--json")
ctl = subprocess.Popen(PID_CMD, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
time.sleep(2.0)
during = pamctl("status", "--json")
sf_blocked = pamctl("safety", "status", "--json")
pamctl("safety", "reset")
time.sleep(1.5)
sf_after = pamctl("safety", "status", "--json")
ctl.send_signal(signal.SIGTERM)
ctl.wait()
srv.stop()
rows = read_csv(rec)
trip = next(i for i, r in enumerate(rows) if r["safety_state"] == "1")
check(float(rows[trip]["t_s"]) > 3.5, f"watchdog: no trip while the controller ran (first at {rows[trip]['t_s']} s)")
last_cmd = max(i for i in range(trip) if rows[i]["last_valve_seq"] != rows[i - 1]["last_valve_seq"])
age_ms = (float(rows[trip]["t_s"]) - float(rows[last_cmd]["t_s"])) * 1e3
print(f"# watchdog: last command applied at t = {rows[last_cmd]['t_s']} s, trip at {rows[trip]['t_s']} s: "
      f"{age_ms:.1f} ms (timeout {timeout_s * 1e3:.0f} ms)", flush=True)
check(rows[trip]["safety_cause"] == "3", f"watchdog: cause {rows[trip]['safety_cause']} == 3 (watchdog)")
check(age_ms <= timeout_s * 1e3 + 2.0 + 1e-6, f"watchdog: trip {age_ms:.1f} ms after the last command "
      f"(<= {timeout_s * 1e3:.0f} ms + 2 periods)")
after_trip = rows[trip + 1:trip + 500]
check(all(r["valve_mode"] == "1" for r in after_trip), "watchdog: the safe valve (HOLD) from the next period on")
blocked = during["rejected"]["blocked"] - before["rejected"]["blocked"]
check(blocked > 50, f"watchdog: {blocked} commands of the restarted controller refused while tripped")
check(sf_blocked["state"] == "tripped", "watchdog: still tripped while the new controller runs")
reset = next(i for i in range(trip, len(rows)) if rows[i]["safety_state"] == "0")
check(all(r["valve_mode"] == "1" for r in rows[trip + 1:reset]), "watchdog: no command applied before the reset")
check(any(r["valve_mode"] == "3" for r in rows[reset:]), "watchdog: after the reset the controller's commands apply")
check(sf_after["state"] == "normal", f"watchdog: normal after the reset ({sf_after['state']})")
finish()
