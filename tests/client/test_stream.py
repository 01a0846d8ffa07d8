#!/usr/bin/env python3
"""client_stream: libpamhil-client's sample subscription, its reader option
and its waits (docs/client.md, "Samples"). tests/client/client_stream.c
against a sim pamhild at 1 kHz (the subscription sees every PlantState of
2000 periods in order, none missing), a lockstep pamhild (500 one-period
steps with their StepReply: every state and reply by subscription too,
flush, status_after), and no server (a ServerStatus-only session creates
no PlantState reader: Cyclone's DCPSSubscription says so; a subscription
adds one; the default session has one). DOMAIN and DOMAIN + 1."""
import json
import os
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "integration"))
from harness import BUILD, Server, check, finish  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 86
STREAM = os.path.join(BUILD, "tests", "client", "client_stream")


def stream(dom, *args):
    cmd = [STREAM, "--domain", str(dom)] + [str(x) for x in args]
    print("+ " + " ".join(cmd), flush=True)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    sys.stdout.write(r.stderr)
    try:
        res = json.loads(r.stdout)
    except ValueError:
        res = {}
    print(f"# {res}", flush=True)
    return r.returncode, res


rc, res = stream(domain + 1, "readers")
check(rc == 0 and res.get("ok"), f"a ServerStatus-only session: {res.get('status_only')} readers, a step "
      f"refused, a subscription adds its PlantState reader, the default session has one ({res})")

sim = Server(["--rate", "1000"], domain)
lock = Server(["--mode", "lockstep"], domain + 1)
try:
    check(sim.wait_ready(60) and lock.wait_ready(60), "pamhild sim (1 kHz) and lockstep started")
    rc, res = stream(domain, "sim", 2000)
    check(rc == 0 and res.get("ok") and res.get("rate_hz") == 1000.0,
          f"sim: {res.get('states')} PlantStates by subscription, {res.get('gaps')} missing, "
          f"{res.get('out_of_order')} out of order ({res})")
    rc, res = stream(domain + 1, "lockstep", 500)
    check(rc == 0 and res.get("ok"), f"lockstep: {res.get('steps')} steps, {res.get('states')} states and "
          f"{res.get('replies')} replies by subscription, {res.get('mismatched')} replies unlike their state ({res})")
finally:
    for name, srv in (("sim", sim), ("lockstep", lock)):
        check(srv.stop() == 0, f"pamhild {name} stopped")
finish()
