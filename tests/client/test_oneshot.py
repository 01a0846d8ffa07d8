#!/usr/bin/env python3
"""oneshot: no one-shot sample is lost to discovery (docs/topics.md,
"Confirmed delivery"). With `stress-ng --cpu 1` beside them, 100 fresh
client processes in a row (tests/client/client_oneshot.c), each opening a
libpamhil-client session and sending one sample: 50 a Disturbance (load
change, each its own mass) to a sim pamhild, 50 a StepRequest (one period)
to a lockstep pamhild, both servers started once; then a few each against
a server started a moment before. Every client is confirmed; the servers
agree: one "fault injected" line per Disturbance with its mass (a resend is
neither applied nor logged again), the lockstep server's periods = the
steps, nothing rejected."""
import json
import os
import re
import shutil
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "integration"))
from harness import BUILD, Server, check, finish  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 85
ONESHOT = os.path.join(BUILD, "tests", "client", "client_oneshot")
N = int(os.environ.get("PAMHIL_ONESHOT_N", "100"))
FRESH = 3  # per kind, against servers just started


def client(dom, *args):
    r = subprocess.run([ONESHOT, "--domain", str(dom)] + [str(x) for x in args], capture_output=True, text=True,
                       timeout=120)
    if r.returncode != 0:
        sys.stdout.write(r.stderr)
    try:
        res = json.loads(r.stdout)
    except ValueError:
        res = {}
    return r.returncode, res


stress = None
if shutil.which("stress-ng"):
    stress = subprocess.Popen(["stress-ng", "--cpu", "1", "--timeout", "900"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    print("# stress-ng --cpu 1 beside the clients", flush=True)
else:
    print("# no stress-ng: the clients run without it", flush=True)
try:
    sim = Server(["--rig-id", "1"], domain)
    lock = Server(["--mode", "lockstep", "--rig-id", "1"], domain + 1)
    check(sim.wait_ready(60) and lock.wait_ready(60), "pamhild sim and lockstep started")
    masses, confirmed, steps, resent = [], 0, 0, 0
    for k in range(N):
        if k % 2 == 0:
            kg = round(1.0 + 0.01 * k, 2)
            rc, res = client(domain, "disturb", kg)
            ok = rc == 0 and res.get("confirmed") and res.get("load_kg") == kg
            masses.append(kg)
        else:
            rc, res = client(domain + 1, "step")
            ok = rc == 0 and res.get("confirmed")
            steps += ok
        confirmed += bool(ok)
        resent += res.get("resends", 0) > 0
        if not ok:
            check(False, f"client {k + 1}: exit {rc}, {res}")
    check(confirmed == N, f"{confirmed} of {N} fresh clients confirmed")
    print(f"# {resent} of {N} clients sent their sample (or a probe) again before the echo came", flush=True)
    rc, st_lock = client(domain + 1, "status")
    rc2, st_sim = client(domain, "status")
    check(st_lock.get("periods") == steps, f"the lockstep server stepped {st_lock.get('periods')} periods "
          f"== {steps} confirmed steps")
    check(st_lock.get("rejected_total") == 0 and st_sim.get("rejected_total") == 0,
          f"nothing rejected (lockstep {st_lock.get('rejected_total')}, sim {st_sim.get('rejected_total')})")
    for name, srv in (("sim", sim), ("lockstep", lock)):
        check(srv.stop() == 0, f"pamhild {name} stopped")
    logged = [float(m) for m in re.findall(r"fault injected: kind 1 value ([\d.eE+-]+)", sim.text())]
    check(sorted(logged) == sorted(masses), f"the sim server applied {len(logged)} Disturbances, each once "
          f"== the {len(masses)} sent")

    for k in range(FRESH):
        srv = Server(["--mode", "lockstep"], domain + 2)  # the client starts at once, not after "serving"
        rc, res = client(domain + 2, "step")
        check(rc == 0 and res.get("confirmed") and res.get("period") == 1,
              f"a step to a lockstep server just started: confirmed, period {res.get('period')} == 1")
        check(srv.stop() == 0, "that server stopped")
        srv = Server([], domain + 2)
        kg = 7.5 + k
        rc, res = client(domain + 2, "disturb", kg)
        check(rc == 0 and res.get("confirmed") and res.get("load_kg") == kg,
              f"a Disturbance to a sim server just started: confirmed and applied ({res})")
        check(srv.stop() == 0, "that server stopped")
        n = len(re.findall(r"fault injected: kind 1", srv.text()))
        check(n == 1, f"that server applied it once ({n})")
finally:
    if stress is not None:
        stress.terminate()
        stress.wait(30)
finish()
