#!/usr/bin/env python3
"""Every kind of bad DDS sample is rejected and counted by cause in
ServerStatus while the plant runs on, and none of them reaches the plant:
the good command sent between them is the one applied."""
import json
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from harness import Server, check, client, finish, read_csv  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 12
tmp = tempfile.mkdtemp(prefix="pamhil-bad-")
rec = os.path.join(tmp, "rec.csv")
# the watchdog is off: these raw one-shot writers are no live controller
srv = Server(["--rate", "1000", "--record", rec, "--set", "safety.watchdog_enabled=false"], domain)
if not check(srv.wait_ready(), "pamhild started"):
    finish()

REJECT = ["not_finite", "mode_range", "u_range", "force_range", "unknown_rig", "stale",
          "out_of_order", "blocked", "fault_range", "mailbox_full", "lockstep", "can_frame", "server_command"]


def status():
    return json.loads(client(domain, "status").stdout)


before = status()
client(domain, "raw-valve", 2, 0.0, 5)            # good: FILL, seq 5
bad = [
    (["raw-valve", 9, 0.0, 6], "mode_range"),
    (["raw-valve", -1, 0.0, 7], "mode_range"),
    (["raw-valve", 3, 1.5, 8], "u_range"),
    (["raw-valve", 3, "nan", 9], "not_finite"),
    (["raw-valve", 3, "inf", 10], "not_finite"),
    (["raw-operator", 1e6], "force_range"),
    (["raw-operator", "nan"], "not_finite"),
    (["raw-disturb", 42, 0, 0, -1], "fault_range"),
    (["raw-disturb", 1, -5, 0, -1], "fault_range"),
    (["raw-disturb", 2, 0.1, 9, -1], "fault_range"),
    (["raw-disturb", 5, 1.0, 0, -1], "fault_range"),
    (["raw-step", 1], "lockstep"),                  # no steps in sim mode
    (["raw-servercmd", 9], "mode_range"),
    (["raw-servercmd", 1, "/etc/pamhil-bad-samples.csv"], "server_command"),  # a path, not a name
]
expect = {k: 0 for k in REJECT}
for args, cause in bad:
    client(domain, *args)
    expect[cause] += 1
# one writer: 20, 21 are new, the repeat of 21 is a resend (ignored, not
# counted: docs/topics.md "Confirmed delivery"), the late 19 is out of order
client(domain, "raw-valve", 2, 0.0, 20, 21, 21, 19)
expect["out_of_order"] += 1
# a sample for another rig
client(domain, "--rig-id", 99, "raw-valve", 2, 0.0, 1)
expect["unknown_rig"] += 1
time.sleep(0.5)
after = status()
for i, name in enumerate(REJECT):
    got = after["rejected"][i] - before["rejected"][i]
    check(got == expect[name], f"rejected[{name}] grew by {got}, expected {expect[name]}")
check(after["periods"] > before["periods"] + 400, f"the plant ran on: {after['periods'] - before['periods']} periods")
check(after["safety_state"] == 0, "safety state NORMAL")
rc = srv.stop()
check(rc == 0, f"exit status {rc}")
rows = read_csv(rec)
applied = {(r["valve_mode"], r["last_valve_seq"]) for r in rows}
check(("2", "5") in applied, "the good FILL (seq 5) was applied")
modes = {r["valve_mode"] for r in rows[:-1]}
check(modes <= {"1", "2"}, f"no bad command reached the plant (valve modes seen: {sorted(modes)})")
check(all(float(r["operator_force_N"]) == 0.0 for r in rows), "no bad operator force reached the plant")
check(all(r["faults"] == "0" for r in rows), "no bad fault reached the plant")
finish()
