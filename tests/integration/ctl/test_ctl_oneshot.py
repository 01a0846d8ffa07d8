"""test_ctl_oneshot.py - pamctl's one-shot verbs against a pamhild started a
moment before (no wait for its ServerStatus first): each round a fresh
pamhild and a fresh pamctl. `disturb` must exit 0 only once the server has
the Disturbance (its log says "fault injected"), and in lockstep `step 1` on
a fresh server must step (the StepRequest that raced discovery before
libpamhil-client confirmed it). Rounds are counted, never timed."""
import os
import subprocess
import tempfile

from ctl_harness import TEST_WATCHDOG, check, parse_args, run

ROUNDS = 8

args = parse_args()
applied = stepped = 0
for k in range(ROUNDS):
    with tempfile.NamedTemporaryFile(prefix="pamhild-oneshot-", suffix=".log", mode="w+") as log:
        srv = subprocess.Popen([args.pamhild, "--mode", args.mode, "--domain", str(args.domain), "--rig-id",
                                str(args.rig), "--duration", "120"] + TEST_WATCHDOG,
                               stdout=log, stderr=subprocess.STDOUT)
        try:
            ctl = [args.pamctl, "--domain", args.domain, "--rig-id", args.rig, "--timeout", "30"]
            p = run(ctl + ["disturb", "load", "20"])
            check(p.returncode == 0 and "load_change 20 now: acknowledged" in p.stdout,
                  f"round {k}: disturb load 20 on a fresh server: {p.stdout.strip()} {p.stderr.strip()}")
            if args.mode == "lockstep":
                p = run(ctl + ["step", "1"])
                check(p.returncode == 0 and p.stdout.startswith("stepped 1 period: period 1,"),
                      f"round {k}: step 1 on a fresh server: {p.stdout.strip()} {p.stderr.strip()}")
                stepped += 1
        finally:
            srv.terminate()
            srv.wait(timeout=60)
        log.seek(0)
        text = log.read()
        check("fault injected" in text, f"round {k}: the server applied the Disturbance")
        applied += 1
print(f"{applied} of {ROUNDS} Disturbances applied and confirmed"
      + (f", {stepped} of {ROUNDS} first steps stepped" if args.mode == "lockstep" else ""), flush=True)
