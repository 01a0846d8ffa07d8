#!/usr/bin/python3
"""bench_python.py - how fast the Python PID (examples/python/pid.py, on the
pamhil package over libpamhil-client) steps pamhild in lockstep at 1 kHz with
one command a period, beside the C PID (examples/pamhil-pid) in the same run
(a benchmark, not a test: it asserts nothing, it prints ratios;
docs/benchmarks.md, "Python client", records them).

Each round starts pamhild --mode lockstep --rate 1000 and runs on it, one
after the other (set point 0.8 m, --duration plant seconds, one period per
StepRequest):
  C          examples/pamhil-pid --reset (its own DDS loop, inside a Cyclone
             listener);
  lib-step   tests/client/client_pid.c (libpamhil-client's C user, built
             here against the build's header and library): the same law with
             pamhil_client_step_with per period;
  lib-listen the same with pamhil_client_run_lockstep;
  py-listen  pid.py --reset (its default loop: Client.run_lockstep, the loop,
             Python included, on Cyclone's receive thread);
  py-step    pid.py --reset --loop step, Client.step_with per period (the
             caller's thread).
py-step against lib-step, py-listen against lib-listen, is what Python and
ctypes add to the same library call. Each reports its control loop's real-time factor (plant time over wall
time; client_pid: over the sum of its steps) and its step round trip p50 /
p99 (StepRequest written -> its state in hand; for pid.py measured around the
call in Python: the ctypes call and the hand-off included). --fifo PRIO (root):
pamhild and every controller under chrt -f PRIO, so that the other processes
of a busy machine do not preempt the loop.

Printed per round and as the median over the rounds; the goal (issue 19): the
Python PID >= 10x real time.

usage: /usr/bin/python3 tests/python/bench_python.py [--build DIR] [--rounds N]
       [--duration S] [--domain N] [--pin] [--fifo PRIO]     (meson compile -C build bench-python)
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
ap.add_argument("--fifo", type=int, default=0, help="SCHED_FIFO priority of pamhild and the controllers (root)")
a = ap.parse_args()
if a.fifo and os.geteuid() != 0:
    sys.exit("bench_python.py: --fifo needs root")
if a.rounds < 1:
    sys.exit("bench_python.py: --rounds must be >= 1")
os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.join(top, "tests", "cyclonedds-loopback.xml"))
os.environ["PYTHONPATH"] = os.path.join(a.build, "python")
os.environ.setdefault("PAMHIL_CLIENT_LIBRARY", os.path.join(a.build, "server", "client", "libpamhil-client.so"))
pamhild = os.path.join(a.build, "server", "pamhild", "pamhild")
fifo = ["chrt", "-f", str(a.fifo)] if a.fifo else []
pin = ["taskset", "-c", "0"] if a.pin else []
common = ["0.8", "--domain", str(a.domain), "--reset", "--duration", f"{a.duration:g}", "--rate", "1000", "--json"]
lib_common = ["--domain", str(a.domain), "--periods", str(int(a.duration * 1000)), "--setpoint", "0.8"]
PID_PY = os.path.join(top, "examples", "python", "pid.py")


def build_client_pid():
    """tests/client/client_pid.c against the build's header and library"""
    exe = os.path.join(a.build, "tests", "python", "bench_client_pid")
    lib = os.path.join(a.build, "server", "client")
    subprocess.run(["cc", "-O2", "-I", os.path.join(top, "server", "client"), os.path.join(top, "tests", "client",
                    "client_pid.c"), "-o", exe, "-L", lib, "-Wl,-rpath," + lib, "-lpamhil-client", "-lm"], check=True)
    return exe


client_pid = build_client_pid()
CONTROLLERS = {
    "C": [os.path.join(a.build, "examples", "pamhil-pid")] + common,
    "lib-step": [client_pid, "--loop", "step"] + lib_common,
    "lib-listen": [client_pid, "--loop", "listener"] + lib_common,
    "py-listen": [sys.executable, PID_PY] + common,
    "py-step": [sys.executable, PID_PY, "--loop", "step"] + common,
}


def median(v):
    v = sorted(x for x in v if x == x)
    if not v:
        return float("nan")
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])


def start_server():
    srv = subprocess.Popen(fifo + [pamhild, "--mode", "lockstep", "--rate", "1000", "--domain", str(a.domain)],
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
    out = subprocess.run(pin + fifo + CONTROLLERS[name], capture_output=True, text=True, timeout=900)
    if out.returncode != 0 and not name.startswith("lib"):  # client_pid: 1 when the arm did not settle
        sys.exit(f"bench_python.py: {name} failed ({out.returncode}): {out.stderr}")
    r = json.loads(out.stdout.strip().splitlines()[-1])
    if name.startswith("lib"):  # client_pid's keys as pid.py's
        r = {"real_time_factor": r["rtf"], "step_rtt_p50_us": r["step_p50_us"], "step_rtt_p99_us": r["step_p99_us"],
             "final_position_m": r["final_arm_position_m"], "tripped_states": int(r["tripped"])}
    return r


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


print(f"{a.rounds} rounds: pamhild --mode lockstep --rate 1000, then the C PID, pid.py (run_lockstep) and "
      f"pid.py --loop step (step_with), with client_pid (libpamhil-client in C) in both loops, each for "
      f"{a.duration:g} s of plant time at one command a period{', pinned to core 0' if a.pin else ''}"
      f"{f', SCHED_FIFO {a.fifo}' if a.fifo else ''}; domain {a.domain}", flush=True)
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
for py, lib in (("py-listen", "lib-listen"), ("py-step", "lib-step")):
    q = median([r["real_time_factor"] / c["real_time_factor"] for r, c in zip(rows[py], rows[lib])])
    print(f"{py} / {lib} (what Python adds to the same library call): {q:.2f} of the real-time factor")
print("goal (issue 19): the Python PID (py-listen, pid.py as it comes) >= 10x real time at 1 kHz with one command a period")
