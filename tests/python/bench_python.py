#!/usr/bin/python3
"""bench_python.py - how fast the Python PID (examples/python/pid.py, on the
pamhil package over libpamhil-client) steps pamhild in lockstep at 1 kHz with
one command a period, beside the C PID (examples/pamhil-pid) in the same run
(a benchmark, not a test: it asserts nothing, it prints ratios;
docs/benchmarks.md, "Python client", records them).

Each round starts pamhild --mode lockstep --rate 1000 and runs on it, one
after the other (set point 0.8 m, --reset, --duration plant seconds,
--rate 1000: one period per StepRequest, --json):
  C          examples/pamhil-pid (its loop inside a Cyclone listener);
  py-step    pid.py, Client.step_with per period (the caller's thread);
  py-listen  pid.py --listener, Client.run_lockstep (the loop, Python
             included, on Cyclone's receive thread).
Each reports its control loop's wall time (the real-time factor: plant time
over wall time) and its step round trip p50 / p99 (StepRequest written -> its
state in hand; for pid.py measured around the call in Python, so it includes
the ctypes call and the hand-off).

Printed per round and as the median over the rounds; the goal (issue 19): the
Python PID >= 10x real time.

usage: /usr/bin/python3 tests/python/bench_python.py [--build DIR] [--rounds N]
       [--duration S] [--domain N] [--pin]     (meson compile -C build bench-python)
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.abspath(os.path.join(here, "..", ".."))
ap = argparse.ArgumentParser()
ap.add_argument("--build", default=os.path.join(top, "build"))
ap.add_argument("--rounds", type=int, default=3)
ap.add_argument("--duration", type=float, default=10.0, help="plant seconds per controller run")
ap.add_argument("--domain", type=int, default=118)
ap.add_argument("--pin", action="store_true", help="the controllers on pamhild's comms core (taskset -c 0)")
a = ap.parse_args()
if a.rounds < 1:
    sys.exit("bench_python.py: --rounds must be >= 1")
os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.join(top, "tests", "cyclonedds-loopback.xml"))
os.environ["PYTHONPATH"] = os.path.join(a.build, "python")
os.environ.setdefault("PAMHIL_CLIENT_LIBRARY", os.path.join(a.build, "server", "client", "libpamhil-client.so"))
pamhild = os.path.join(a.build, "server", "pamhild", "pamhild")
pin = ["taskset", "-c", "0"] if a.pin else []
common = ["0.8", "--domain", str(a.domain), "--reset", "--duration", f"{a.duration:g}", "--rate", "1000", "--json"]
CONTROLLERS = {
    "C": [os.path.join(a.build, "examples", "pamhil-pid")],
    "py-step": [sys.executable, os.path.join(top, "examples", "python", "pid.py")],
    "py-listen": [sys.executable, os.path.join(top, "examples", "python", "pid.py"), "--listener"],
}


def median(v):
    v = sorted(x for x in v if x == x)
    if not v:
        return float("nan")
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])


def start_server():
    srv = subprocess.Popen([pamhild, "--mode", "lockstep", "--rate", "1000", "--domain", str(a.domain)],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    t0, err = time.monotonic(), []
    while time.monotonic() - t0 < 20:
        line = srv.stderr.readline()
        if not line:
            break
        err.append(line)
        if "serving rig" in line:
            return srv
    srv.kill()
    sys.exit("bench_python.py: pamhild did not start:\n" + "".join(err))


def run(name):
    out = subprocess.run(pin + CONTROLLERS[name][:1] + CONTROLLERS[name][1:] + common, capture_output=True,
                         text=True, timeout=900)
    if out.returncode != 0:
        sys.exit(f"bench_python.py: {name} failed ({out.returncode}): {out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


print(f"{a.rounds} rounds: pamhild --mode lockstep --rate 1000, then the C PID, pid.py (step_with) and "
      f"pid.py --listener (run_lockstep), each for {a.duration:g} s of plant time at one command a period"
      f"{', pinned to core 0' if a.pin else ''}; domain {a.domain}", flush=True)
print(f"{'round':>5} {'controller':>10} | {'x real time':>11} | {'step p50':>8} {'p99':>6} us | "
      f"{'final X_M':>9} | {'rtf / C':>7}", flush=True)
rows = {n: [] for n in CONTROLLERS}
for rnd in range(1, a.rounds + 1):
    srv = start_server()
    try:
        res = {n: run(n) for n in CONTROLLERS}
    finally:
        srv.send_signal(signal.SIGTERM)
        srv.communicate(timeout=30)
    for n, r in res.items():
        rows[n].append(r)
        print(f"{rnd:>5} {n:>10} | {r['real_time_factor']:>10.1f}x | {r['step_rtt_p50_us']:>8.0f} "
              f"{r['step_rtt_p99_us']:>6.0f}    | {r['final_position_m']:>9.6f} | "
              f"{r['real_time_factor'] / res['C']['real_time_factor']:>7.2f}", flush=True)
        if r["tripped_states"]:
            print(f"      note: {r['tripped_states']} tripped states", flush=True)

print()
print(f"machine: {cpu_model()}, {os.cpu_count()} cpus, {os.uname().release}; load average now "
      f"{os.getloadavg()[0]:.2f}")
print("median over the rounds:")
print(f"{'controller':>10} | {'x real time, 1 kHz':>18} {'= per step':>10} | {'step RTT p50':>12} {'p99':>5} | "
      f"{'rtf / C':>7}")
c_rtf = median([r["real_time_factor"] for r in rows["C"]])
for n, rs in rows.items():
    rtf = median([r["real_time_factor"] for r in rs])
    ratio = median([r["real_time_factor"] / c["real_time_factor"] for r, c in zip(rs, rows["C"])])
    print(f"{n:>10} | {rtf:>17.1f}x {1e3 / rtf:>7.1f} us | {median([r['step_rtt_p50_us'] for r in rs]):>9.0f} us "
          f"{median([r['step_rtt_p99_us'] for r in rs]):>5.0f} | {ratio:>7.2f}")
print("goal (issue 19): the Python PID >= 10x real time at 1 kHz with one command a period")
