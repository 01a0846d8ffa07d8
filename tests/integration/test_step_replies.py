#!/usr/bin/env python3
"""Every StepRequest addressed to a server's rig gets a StepReply: status 0
once stepped, status < 0 naming the cause (-status - 1 = REJECT_*) when
refused, and then nothing was stepped. periods = 0 is a probe: answered at
once with status 0, nothing stepped, nothing counted (the test client's
first contact sends probes until one is answered: docs/topics.md,
"Confirmed delivery"). Refused: periods over 100000;
a named command that never arrives (after 2 s) or that the server refused
(at once, with that command's cause); any request to a server that is not
in lockstep mode. A request for a rig no server hosts is answered by nobody.

Two servers share the domain: rig 1 in lockstep, rig 2 in sim mode."""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
from harness import TESTCLIENT, Server, check, finish  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 66
REJECT_NAMES = ["not_finite", "mode_range", "u_range", "force_range", "unknown_rig", "stale", "out_of_order",
                "blocked", "fault_range", "mailbox_full", "lockstep", "can_frame", "server_command"]
LOCKSTEP, U_RANGE = -(REJECT_NAMES.index("lockstep") + 1), -(REJECT_NAMES.index("u_range") + 1)


contact_refused = {1: 0, 2: 0, 9: 0}  # probes a server not in lockstep refused (and counted)


def probe(rig, periods, valve_seq=0, wait_s=10.0, u=None):
    """One StepRequest (after a ValveCommand seq valve_seq, u if u is given): its reply or None."""
    args = [TESTCLIENT, "--domain", str(domain), "--rig-id", str(rig), "step-probe", "1", "0", str(periods),
            str(valve_seq), str(wait_s)] + ([str(u)] if u is not None else [])
    print("+ " + " ".join(args), flush=True)
    r = subprocess.run(args, capture_output=True, text=True, timeout=wait_s + 60)
    if r.stderr:
        sys.stdout.write(r.stderr)
    res = json.loads(r.stdout)
    contact_refused[rig] += res["contact_refused"]
    return res["replies"][0] if res["replies"] else None


def status(rig):
    r = subprocess.run([TESTCLIENT, "--domain", str(domain), "--rig-id", str(rig), "status"], capture_output=True,
                       text=True, timeout=30)
    return json.loads(r.stdout)


lock = Server(["--mode", "lockstep", "--rig-id", "1"], domain)
sim = Server(["--rig-id", "2"], domain)
check(lock.wait_ready() and sim.wait_ready(), "pamhild rig 1 (lockstep) and rig 2 (sim) started")

r = probe(1, 5)
check(r is not None and r["status"] == 0, f"a valid step: status 0 ({r})")
period = r["period"] if r else 0
cases = [
    ("periods = 0 (a probe)", dict(periods=0), 0),
    ("periods = 100001", dict(periods=100001), LOCKSTEP),
    ("valve_seq 77 never written", dict(periods=5, valve_seq=77), LOCKSTEP),
    ("valve_seq 7 refused by the server (u = 2)", dict(periods=5, valve_seq=7, u=2.0), U_RANGE),
]
for what, kw, want in cases:
    r = probe(1, **kw)
    check(r is not None, f"rig 1, {what}: answered")
    if r is None:
        continue
    cause = REJECT_NAMES[-r["status"] - 1] if r["status"] < 0 else "none"
    check(r["status"] == want, f"rig 1, {what}: status {r['status']} ({cause}) == {want}, after {r['after_s']:.3f} s")
    check(r["period"] == period, f"rig 1, {what}: nothing stepped (period {r['period']} == {period})")
r = probe(1, 5, valve_seq=8, u=0.5)
check(r is not None and r["status"] == 0 and r["period"] == period + 5,
      f"rig 1: a step naming a good command is stepped after the refusals ({r})")

r = probe(2, 5)
check(r is not None and r["status"] == LOCKSTEP,
      f"rig 2 (sim): a StepRequest is refused by its own server, status {r and r['status']} == {LOCKSTEP}")
r = probe(9, 5, wait_s=2.0)
check(r is None, f"rig 9 (no server): no reply from the servers of other rigs ({r})")

s1, s2 = status(1), status(2)
rej1, rej2 = dict(zip(REJECT_NAMES, s1["rejected"])), dict(zip(REJECT_NAMES, s2["rejected"]))
print(f"# rig 1 rejected {rej1}\n# rig 2 rejected {rej2}", flush=True)
check(contact_refused[1] == 0, f"rig 1 (lockstep) answered every probe with status 0 ({contact_refused[1]} refused)")
check(rej1["lockstep"] == 3 and rej1["u_range"] == 1, f"rig 1 counted its refusals: lockstep {rej1['lockstep']} "
      f"== 3, u_range {rej1['u_range']} == 1")
want2 = 1 + contact_refused[2]
check(rej2["lockstep"] == want2, f"rig 2 counted its refusals: lockstep {rej2['lockstep']} == {want2} "
      f"(1 + {contact_refused[2]} first-contact probes)")
check(rej1["unknown_rig"] >= 2 and rej2["unknown_rig"] >= 2,
      f"each counts the other rigs' requests as unknown_rig only ({rej1['unknown_rig']}, {rej2['unknown_rig']})")
for name, srv in (("rig 1", lock), ("rig 2", sim)):
    rc = srv.stop()
    check(rc == 0, f"{name}: exit status {rc}")
finish()
