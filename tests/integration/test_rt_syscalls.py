#!/usr/bin/env python3
"""The RT thread makes no blocking syscall and takes no lock in its steady
state: pamhild runs under strace -f; after the RT thread renames itself
"pamhil-rt" (the end of its warm-up) every syscall it makes must be one of
clock_nanosleep (its period wait) and futex(FUTEX_WAKE) (the sem_post that
wakes the publisher; a wake never blocks). A futex WAIT would be a lock or
a blocking wait; a write/read/mmap would be I/O or allocation. The server
records MCAP and keeps the black box, so the RT thread also hands over each
command it applies (the CSV recording's path is a part of that)."""
import os
import re
import shutil
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from harness import Server, check, client, finish  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 15
if shutil.which("strace") is None:
    print("strace not installed: skipping")
    sys.exit(77)
tmp = tempfile.mkdtemp(prefix="pamhil-strace-")
trace = os.path.join(tmp, "trace.txt")
srv = Server(["--rate", "1000", "--record", os.path.join(tmp, "rec.mcap"),
              "--set", "log.blackbox_s=1", "--set", f"log.record_dir={tmp}",
              "--set", "safety.watchdog_enabled=false"], domain,
             prefix=["strace", "-f", "-qq", "-o", trace])
if not check(srv.wait_ready(60), "pamhild started under strace"):
    finish()
time.sleep(0.5)
client(domain, "raw-valve", 2, 0.0, 1, 2)
client(domain, "raw-disturb", 0, 0, 0, -1)   # separation: a trip, an event through the ring
client(domain, "roundtrip", 30, os.path.join(tmp, "rt.txt"))
time.sleep(0.5)
rc = srv.stop()
check(rc == 0, f"exit status {rc}")

rt_pid, calls = None, {}
bad = []
for line in open(trace):
    m = re.match(r"(\d+)\s+(\w+)\((.*)", line)
    if not m:
        continue
    pid, name, rest = m.groups()
    if rt_pid is None:
        if name == "prctl" and '"pamhil-rt"' in rest:
            rt_pid = pid
        continue
    if pid != rt_pid:
        continue
    calls[name] = calls.get(name, 0) + 1
    if name == "clock_nanosleep":
        continue
    if name == "futex" and "FUTEX_WAKE" in rest:
        continue
    if name in ("exit", "exit_group", "madvise", "munmap", "rt_sigprocmask", "set_robust_list"):
        continue  # the thread ending after the stop flag: outside the loop
    bad.append(line.strip())
check(rt_pid is not None, "found the RT thread's steady-state marker in the trace")
print("RT thread syscalls after warm-up:", calls)
check(calls.get("clock_nanosleep", 0) > 500, f"{calls.get('clock_nanosleep', 0)} period waits traced")
check(not bad, f"no other syscall in the RT loop ({len(bad)} found: {bad[:5]})")
finish()
