#!/usr/bin/env python3
"""The RT thread allocates nothing after its warm-up: pamhild runs with an
interposed malloc (LD_PRELOAD alloc_probe) that counts every allocation of
the RT thread once it has marked itself steady, while commands, operator
input, faults (sensor noise among them), a safety trip and a reset, a
recording and a stimulus (a reference and an operator force replayed every
period, started over by the plant reset) all go through the loop (CSV; and
MCAP with the black box, where the RT thread also hands over each command it
applies). Expect: armed 1, allocations 0."""
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from harness import BUILD, Server, check, client, finish  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 14
tmp = tempfile.mkdtemp(prefix="pamhil-alloc-")
probe_out = os.path.join(tmp, "probe.txt")
probe = os.path.join(BUILD, "tests", "integration", "libpamhil_alloc_probe.so")
stimulus = os.path.join(tmp, "stimulus.csv")
with open(stimulus, "w") as f:
    f.write("t_s,reference_position_m,reference_velocity_m_s,operator_force_N\n"
            "0,0.3,0,0\n0.5,0.3,0,10\n0.5,0.8,0.5,10\n3,0.9,0,-10\n")
MCAP = ["--set", "log.blackbox_s=1", "--set", f"log.record_dir={tmp}"]
for mode, ext, extra in (("sim", "csv", []), ("lockstep", "csv", ["--mode", "lockstep"]),
                         ("sim, MCAP and black box", "mcap", MCAP)):
    srv = Server(["--rate", "1000", "--record", os.path.join(tmp, f"rec-{mode[:3]}.{ext}"), "--stimulus", stimulus,
                  "--set", "safety.watchdog_timeout_s=0.2"] + extra, domain,
                 env={"LD_PRELOAD": probe, "PAMHIL_ALLOC_PROBE_OUT": probe_out})
    if not check(srv.wait_ready(), f"{mode}: pamhild started with the allocation probe"):
        finish()
    if mode.startswith("sim"):
        time.sleep(0.5)  # past the warm-up
        client(domain, "raw-valve", 2, 0.0, 1, 2, 3)       # commands (FILL)
        client(domain, "raw-operator", 20.0)               # operator force
        client(domain, "raw-disturb", 0, 0, 0, -1)         # load separation now: a safety trip
        client(domain, "raw-disturb", 2, 0.01, 1, -1)      # sensor bias
        client(domain, "raw-disturb", 7, 0.001, 1, -1)     # sensor noise, position
        client(domain, "raw-disturb", 7, 5000, 0, -1)      # and pressure
        client(domain, "roundtrip", 50, os.path.join(tmp, "rt.txt"))  # 50 more commands
        time.sleep(1.5)                                     # the watchdog trips too
        client(domain, "raw-servercmd", 0)                  # safety reset
        client(domain, "raw-servercmd", 3)                  # plant reset
        time.sleep(0.5)
    else:
        client(domain, "lockstep-run", 600, os.path.join(tmp, "ls.csv"), timeout=120)
    rc = srv.stop()
    check(rc == 0, f"{mode}: exit status {rc}")
    words = open(probe_out).read().split()
    counts = dict(zip(words[::2], words[1::2]))
    check(counts.get("armed") == "1", f"{mode}: the RT thread armed the probe after its warm-up")
    check(counts.get("allocations") == "0",
          f"{mode}: RT thread allocations after warm-up: {counts.get('allocations')} (frees {counts.get('frees')})")
    if counts.get("allocations") != "0":
        srv.dump()
finish()
