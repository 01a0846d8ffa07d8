#!/usr/bin/env python3
"""client_installed: a lockstep PID written only against <pamhil/client.h>
(tests/client/client_pid.c), built after `meson install --destdir D` with
nothing but `pkg-config --cflags --libs pamhil-client`, runs against a
lockstep pamhild at 1 kHz with one command a period, in both loops (its own
step calls, and the loop on the DDS receive thread): the arm settles at
the set point, nothing trips, and the two loops end at the same position
(a lockstep run is reproducible). The real-time factors are reported, not
asserted (tests/bench/bench_client.py measures them)."""
import json
import os
import subprocess
import sys
import tempfile

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "integration"))
sys.path.insert(0, here)
from harness import BUILD, Server, check, finish  # noqa: E402
from installed import build_installed  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 84
meson = sys.argv[2] if len(sys.argv) > 2 else "meson"

with tempfile.TemporaryDirectory(prefix="pamhil-client-installed-") as work:
    exe, env, flags = build_installed(BUILD, work, os.path.join(here, "client_pid.c"), meson)
    check(not any("dds" in f.lower() and f.startswith("-I") for f in flags),
          f"pkg-config gives no DDS include directory to a user ({' '.join(flags)})")
    srv = Server(["--mode", "lockstep", "--rate", "1000"], domain)
    check(srv.wait_ready(), "pamhild started in lockstep at 1 kHz")
    ends = {}
    for loop in ("step", "listener"):
        cmd = [exe, "--domain", str(domain), "--periods", "3000", "--loop", loop]
        print("+ " + " ".join(cmd), flush=True)
        r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
        sys.stdout.write(r.stderr)
        print(r.stdout.strip(), flush=True)
        res = json.loads(r.stdout) if r.stdout.strip() else {}
        check(r.returncode == 0 and res.get("settled") and not res.get("tripped"),
              f"{loop} loop: exit {r.returncode}, settled at {res.get('final_arm_position_m')} m "
              f"(set point {res.get('setpoint_m')}), tripped {res.get('tripped')}")
        check(res.get("version") == "0.1.0", f"pamhil_client_version() = {res.get('version')}")
        if res:
            ends[loop] = res["final_arm_position_m"]
            print(f"# {loop} loop: real-time factor {res['rtf']:.1f}x, step round trip p50 "
                  f"{res['step_p50_us']:.1f} us, p99 {res['step_p99_us']:.1f} us", flush=True)
    check(len(ends) == 2 and ends["step"] == ends["listener"],
          f"both loops end at the same arm position ({ends})")
    rc = srv.stop()
    check(rc == 0, f"pamhild exit status {rc}")
finish()
