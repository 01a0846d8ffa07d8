#!/usr/bin/env python3
"""pamhild shuts down cleanly on SIGTERM and on SIGINT: exit 0, the last
period applies the safe valve state (HOLD), the recording is complete and
flushed, and --duration ends a run by itself with exit 0."""
import os
import signal
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from harness import Server, check, client, finish, read_csv  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 11
tmp = tempfile.mkdtemp(prefix="pamhil-sigterm-")

for sig in (signal.SIGTERM, signal.SIGINT):
    rec = os.path.join(tmp, f"rec-{sig}.csv")
    srv = Server(["--rate", "1000", "--record", rec, "--set", "safety.watchdog_enabled=false"], domain)
    check(srv.wait_ready(), f"pamhild started ({signal.Signals(sig).name} run)")
    client(domain, "raw-valve", 2, 0.0, 1)  # FILL: the arm is lifting when the signal comes
    time.sleep(1.0)
    rc = srv.stop(sig)
    check(rc == 0, f"{signal.Signals(sig).name}: exit status {rc} == 0")
    rows = read_csv(rec)
    check(len(rows) > 300, f"recording has {len(rows)} rows (> 300 for ~1 s at 1 kHz)")
    periods = [int(r["period"]) for r in rows]
    check(periods == list(range(1, len(rows) + 1)), "recording: every period once, in order")
    check(any(r["valve_mode"] == "2" for r in rows), "recording shows the FILL command applied")
    check(rows[-1]["valve_mode"] == "1", f"last period applied the safe valve (HOLD=1): {rows[-1]['valve_mode']}")
    if rc != 0:
        srv.dump()

# --duration: the server stops by itself
rec = os.path.join(tmp, "rec-duration.csv")
srv = Server(["--rate", "500", "--duration", "1.5", "--record", rec], domain)
check(srv.wait_ready(), "pamhild started (--duration run)")
rc = srv.wait(30)
check(rc == 0, f"--duration 1.5: exit status {rc} == 0")
rows = read_csv(rec)
check(750 <= len(rows) <= 752, f"--duration 1.5 at 500 Hz recorded {len(rows)} periods (750 + the safe stop)")
finish()
