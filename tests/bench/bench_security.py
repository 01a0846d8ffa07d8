#!/usr/bin/env python3
"""bench_security.py - what DDS Security costs (a benchmark, not a test: it
asserts nothing, it prints ratios secured / unsecured measured in the same
run; docs/benchmarks.md records them). Keys from pamhil-keys in a temporary
directory. Each round, unsecured then secured, on one domain:

  1. lockstep round trip: pamhild --mode lockstep --rate 1000 and
     examples/pamhil-pid (--reset: an operator identity, --rate 1000, one
     period per StepRequest, --json): StepRequest written -> its state in
     hand, p50 / p99;
  2. wake-up p99: pamhild --mode sim --rate 1000 with examples/pamhil-pid
     driving it in real time; ServerStatus.wake_latency p99 at the end
     (read by pamctl status --json);
  3. discovery: pamctl status against the running sim server, its wall time
     (participant created, authentication and discovery, the first
     ServerStatus in hand).

usage: python3 tests/bench/bench_security.py [--build DIR] [--rounds N]
       [--duration S] [--domain N]      (meson compile -C build bench-security)
"""
import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.abspath(os.path.join(here, "..", ".."))
ap = argparse.ArgumentParser()
ap.add_argument("--build", default=os.path.join(top, "build"))
ap.add_argument("--rounds", type=int, default=3)
ap.add_argument("--duration", type=float, default=5.0, help="plant seconds per controller run")
ap.add_argument("--domain", type=int, default=202)
a = ap.parse_args()
if a.rounds < 1:
    sys.exit("bench_security.py: --rounds must be >= 1")
os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.join(top, "tests", "cyclonedds-loopback.xml"))
B = a.build
pamhild = os.path.join(B, "server", "pamhild", "pamhild")
pamctl = os.path.join(B, "server", "pamctl", "pamctl")
pid_exe = os.path.join(B, "examples", "pamhil-pid")
testclient = os.path.join(B, "tests", "integration", "pamhil_testclient")
keys = os.path.join(B, "server", "pamhil-keys", "pamhil-keys")


def median(v):
    v = sorted(x for x in v if x == x)
    if not v:
        return float("nan")
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])


def sec(ident):
    return ["--security", ident] if ident else []


def start_server(mode, ident):
    cmd = [pamhild, "--mode", mode, "--rate", "1000", "--domain", str(a.domain)] + sec(ident)
    srv = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    err = []
    while True:
        line = srv.stderr.readline()
        if not line:
            break
        err.append(line)
        if "serving rig" in line:
            return srv
    srv.kill()
    sys.exit("bench_security.py: pamhild did not start:\n" + "".join(err))


def stop(srv):
    srv.send_signal(signal.SIGTERM)
    srv.communicate(timeout=30)


def pid(ident, duration):
    cmd = [pid_exe, "0.8", "--domain", str(a.domain), "--reset", "--duration", f"{duration:g}",
           "--rate", "1000", "--json"] + sec(ident)
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if out.returncode != 0:
        sys.exit(f"bench_security.py: pamhil-pid failed ({out.returncode}): {out.stderr}")
    return json.loads(out.stdout)


def status(ident):
    t0 = time.monotonic()
    out = subprocess.run([pamctl, "--domain", str(a.domain), "--timeout", "30"] + sec(ident) + ["status", "--json"],
                         capture_output=True, text=True, timeout=60)
    dt = time.monotonic() - t0
    if out.returncode != 0:
        sys.exit(f"bench_security.py: pamctl status failed: {out.stderr}")
    return json.loads(out.stdout), dt


def one(ident_srv, ident_op, ident_obs):
    r = {}
    srv = start_server("lockstep", ident_srv)
    try:
        j = pid(ident_op, a.duration)
        r["rtt_p50"], r["rtt_p99"] = j["step_rtt_p50_us"], j["step_rtt_p99_us"]
    finally:
        stop(srv)
    srv = start_server("sim", ident_srv)
    try:
        pid(ident_op, a.duration)
        st, dt = status(ident_obs)
        r["wake_p99"] = st["wake_latency_us"]["p99"]
        r["status_s"] = dt
    finally:
        stop(srv)
    return r


tmp = tempfile.mkdtemp(prefix="pamhil-bench-sec-")
K = os.path.join(tmp, "keys")
subprocess.run([keys, "init", K], check=True, stdout=subprocess.DEVNULL)
for name, role in (("srv", "server"), ("op", "operator"), ("obs", "observer")):
    subprocess.run([keys, "add", K, name, role], check=True, stdout=subprocess.DEVNULL)
ids = [os.path.join(K, n) for n in ("srv", "op", "obs")]
print(f"bench_security: {a.rounds} rounds, lockstep and sim at 1 kHz, pamhil-pid {a.duration:g} plant s, "
      f"domain {a.domain}", flush=True)
print(f"{'round':>5} {'':>9} | {'rtt p50':>8} {'p99':>7} | {'wake p99':>8} | {'status s':>8}")
rows = []
for rnd in range(1, a.rounds + 1):
    plain = one(None, None, None)
    secured = one(*ids)
    for name, x in (("unsecured", plain), ("secured", secured)):
        print(f"{rnd:>5} {name:>9} | {x['rtt_p50']:>8.0f} {x['rtt_p99']:>7.0f} | {x['wake_p99']:>8.1f} | "
              f"{x['status_s']:>8.3f}", flush=True)
    rows.append((plain, secured))
shutil.rmtree(tmp, ignore_errors=True)


def ratio(key):
    return median([s[key] / p[key] for p, s in rows if p[key] > 0])


print(f"median over {a.rounds} rounds, secured / unsecured: lockstep round trip p50 {ratio('rtt_p50'):.2f}x, "
      f"p99 {ratio('rtt_p99'):.2f}x; sim wake-up p99 {ratio('wake_p99'):.2f}x; pamctl status "
      f"(participant + discovery + first ServerStatus) {median([s['status_s'] for _, s in rows]):.3f} s secured "
      f"against {median([p['status_s'] for p, _ in rows]):.3f} s ({ratio('status_s'):.2f}x)")
