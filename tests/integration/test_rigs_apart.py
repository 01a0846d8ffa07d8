#!/usr/bin/env python3
"""Rigs kept apart on one DDS domain: two pamhild (rigs 1 and 2) with a
10 Hz HOLD controller each, safety.watchdog_timeout_s = 0.15 (50 ms of
slack over the controllers' period), a stray writer streaming
ValveCommands for rig 9 (which nobody hosts) and StepRequests to both sim
servers. Another rig's samples must never trip this rig (before, the DDS
deadline missed on the rig-9 instance tripped the watchdog of every
server within 0.2 s), must count only as `unknown_rig`, and every refused
StepRequest is answered with status < 0.

A trip is unexpected unless the controller's own silence explains it: it
came within a gap of at least the watchdog timeout between two of the
controller's writes (on this shared VM the host stops a process for ~0.1 s
now and then). The controller follows its SafetyEvents, notes each trip and
resets the safety layer so that the run goes on, as the soak tests do. The
test fails on any unexpected trip.

50 ms of slack is less than the normal-priority DDS path of a loaded
two-core machine keeps: with other work on both cores the servers' receive
threads were late by more than that about 3 times a minute, on both
servers at once (a 10-minute run here: 30 and 26 trips, none with a rig-9
sample anywhere near). What is judged here is the separation of the rigs,
not the machine's load, so as root the servers run under SCHED_FIFO 50
(Cyclone's threads inherit it; the RT thread keeps its 80) and the
controllers under SCHED_FIFO 60.

The duration is ~25 s in the suite; PAMHIL_RIGS_APART_DURATION_S=600 runs
the ten-minute soak of issue 9 (figures printed at the end).
PAMHIL_TEST_PAMHILD runs another pamhild binary (e.g. an older build)."""
import json
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from harness import TESTCLIENT, Server, check, finish  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 68
duration = float(os.environ.get("PAMHIL_RIGS_APART_DURATION_S", "25"))
harness.PAMHILD = os.environ.get("PAMHIL_TEST_PAMHILD", harness.PAMHILD)
RIGS = (1, 2)
STRAY = 9
WATCHDOG_S = 0.15
CONTROL_HZ = 10
PROBE_EVERY_S = 1.0
REJECT_NAMES = ["not_finite", "mode_range", "u_range", "force_range", "unknown_rig", "stale", "out_of_order",
                "blocked", "fault_range", "mailbox_full", "lockstep", "can_frame", "server_command"]
UNKNOWN_RIG, LOCKSTEP = REJECT_NAMES.index("unknown_rig"), REJECT_NAMES.index("lockstep")

# The controllers are what the watchdog judges: as root they get SCHED_FIFO (below the servers'
# RT threads), so that a loaded machine delays them less than the 50 ms of slack.
rt = ["chrt", "-f", "60"] if os.geteuid() == 0 and shutil.which("chrt") else []


def client(rig, *args):
    cmd = [TESTCLIENT, "--domain", str(domain), "--rig-id", str(rig)] + [str(a) for a in args]
    print("+ " + " ".join(cmd), flush=True)
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def result(p, timeout):
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
    if err:
        sys.stdout.write(err)
    try:
        return json.loads(out.strip().splitlines()[-1])
    except (ValueError, IndexError):
        print(out)
        return None


def status(rig):
    r = subprocess.run([TESTCLIENT, "--domain", str(domain), "--rig-id", str(rig), "status"], capture_output=True,
                       text=True, timeout=30)
    try:
        return json.loads(r.stdout)
    except ValueError:
        print(r.stdout, r.stderr)
        return None


servers = {}
srv_rt = ["chrt", "-f", "50"] if rt else None
for rig in RIGS:
    servers[rig] = Server(["--rig-id", str(rig), "--set", f"safety.watchdog_timeout_s={WATCHDOG_S}"], domain,
                          prefix=srv_rt)
for rig in RIGS:
    check(servers[rig].wait_ready(), f"pamhild rig {rig} started")

t_start = time.monotonic()
# the controllers outlive the rest by a few seconds: the check while they run comes first
ctl = {rig: subprocess.Popen(rt + [TESTCLIENT, "--domain", str(domain), "--rig-id", str(rig), "hold-stream",
                                   str(CONTROL_HZ), f"{duration + 4:g}", str(WATCHDOG_S)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for rig in RIGS}
stray = client(STRAY, "stray-stream", 2, f"{duration:g}")
n_probes = max(1, int(duration / PROBE_EVERY_S) - 1)
probes = {rig: client(rig, "step-probe", n_probes, PROBE_EVERY_S, 1, 0, 5) for rig in RIGS}
nobody = client(STRAY, "step-probe", 3, 1.0, 1, 0, 1.0)

probe_res = {rig: result(probes[rig], duration + 60) for rig in RIGS}
stray_res = result(stray, duration + 60)
nobody_res = result(nobody, 60)
while time.monotonic() - t_start < duration + 1:
    time.sleep(0.1)
during = {rig: status(rig) for rig in RIGS}  # the controllers still run
ctl_res = {rig: result(ctl[rig], duration + 60) for rig in RIGS}
# the controllers are gone: each watchdog trips, as it should (wait for it; it is judged below)
after = {}
for rig in RIGS:
    t_wait = time.monotonic()
    after[rig] = status(rig)
    while (after[rig] is not None and during[rig] is not None and time.monotonic() - t_wait < 10 and
           after[rig]["safety_trips"] <= during[rig]["safety_trips"]):
        time.sleep(0.1)
        after[rig] = status(rig)
for rig in RIGS:
    rc = servers[rig].stop()
    check(rc == 0, f"pamhild rig {rig}: exit status {rc}")

print(f"# {duration:g} s, watchdog {WATCHDOG_S} s, controllers {CONTROL_HZ} Hz"
      f"{' (SCHED_FIFO 60, servers 50)' if rt else ''}, stray writer rig {STRAY} at 2 Hz, "
      f"StepRequests every {PROBE_EVERY_S:g} s", flush=True)
check(stray_res is not None and stray_res["sent"] > 0, f"the stray writer for rig {STRAY} wrote "
      f"{stray_res and stray_res['sent']} ValveCommands")
for rig in RIGS:
    st, fin, c, pr = during[rig], after[rig], ctl_res[rig], probe_res[rig]
    if st is None or fin is None or c is None or pr is None:
        check(False, f"rig {rig}: every program reported (status {st is not None}/{fin is not None}, "
              f"controller {c is not None}, probe {pr is not None})")
        continue
    rej = dict(zip(REJECT_NAMES, fin["rejected"]))
    print(f"# rig {rig}: controller sent {c['sent']} (latest wake {c['late_max_ms']:.1f} ms late, longest gap "
          f"{c['gap_max_ms']:.1f} ms); server applied {fin['commands_applied']} superseded "
          f"{fin['commands_superseded']}; rejected { {k: v for k, v in rej.items() if v} }; trips while the "
          f"controller ran {st['safety_trips']} (seen by it {c['trips']}, unexpected {c['trips_unexplained']}; "
          f"its gaps >= {WATCHDOG_S} s: {c['gaps_over_watchdog']}), after it stopped {fin['safety_trips']}; "
          f"StepRequests {pr['sent']}, answered {pr['answered']}", flush=True)
    for t in c["trip_list"]:
        print(f"#   trip at {t['t_s']:.3f} s, cause {t['cause']}: "
              f"{'in a gap of its controller' if t['own_gap'] else 'UNEXPECTED'}", flush=True)
    check(c["trips_unexplained"] == 0, f"rig {rig}: no unexpected trip ({c['trips']} trips, "
          f"{c['trips'] - c['trips_unexplained']} after a gap >= {WATCHDOG_S} s in its own controller's commands)")
    check(st["safety_trips"] == c["trips"], f"rig {rig}: the controller saw every trip the server counted "
          f"({c['trips']} of {st['safety_trips']})")
    check(rej["unknown_rig"] > 0, f"rig {rig}: the other rigs' samples were seen and counted unknown_rig "
          f"({rej['unknown_rig']})")
    own_rejected = sum(v for k, v in rej.items() if k not in ("unknown_rig", "lockstep"))
    bad = sum(v for k, v in rej.items() if k not in ("unknown_rig", "lockstep", "blocked"))
    # a command written before the server's reader discovered the writer never reaches it
    # (the client saw it not applied: `unseen`); from the first one seen on, all are counted
    check(c["sent"] - c["unseen"] == fin["commands_applied"] + fin["commands_superseded"] + own_rejected,
          f"rig {rig}: sent {c['sent']} - unseen at the start {c['unseen']} = applied {fin['commands_applied']} "
          f"+ superseded {fin['commands_superseded']} + rejected {own_rejected}")
    check(bad == 0 and (rej["blocked"] == 0 or c["trips"] > 0),
          f"rig {rig}: none of its own controller's commands rejected but while tripped ({bad}, blocked "
          f"{rej['blocked']})")
    statuses = {r["status"] for r in pr["replies"]}
    check(pr["answered"] == pr["sent"] and statuses == {-(LOCKSTEP + 1)},
          f"rig {rig}: every refused StepRequest answered ({pr['answered']} of {pr['sent']}, status {statuses}: "
          f"-{LOCKSTEP + 1} = lockstep)")
    # the test client's first contact sends probes until one is answered (docs/topics.md,
    # "Confirmed delivery"): a sim server refuses and counts those too
    check(rej["lockstep"] == pr["sent"] + pr["contact_refused"], f"rig {rig}: each refused StepRequest "
          f"counted once (lockstep {rej['lockstep']} = {pr['sent']} + {pr['contact_refused']} first-contact probes)")
    check(fin["safety_trips"] == st["safety_trips"] + 1, f"rig {rig}: once its controller stopped, its own "
          f"watchdog tripped ({fin['safety_trips']} trips)")
if nobody_res is not None:
    # nobody hosts rig 9: the server of a rig answers its requests, no other one does
    check(nobody_res["answered"] == 0, f"a StepRequest for rig {STRAY} (no server) gets no reply from the "
          f"servers of rigs {RIGS} ({nobody_res['answered']} replies)")
finish()
