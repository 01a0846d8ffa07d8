#!/usr/bin/env python3
"""bench_lockstep.py - how fast a controller can step pamhild in lockstep,
against DDS's own round trip measured in the same run (a benchmark, not a
test: it asserts nothing, it prints ratios; docs/benchmarks.md records them).

Each round runs every setup below, and in each, back to back on one domain:
  1. ddsperf ping / pong on loopback (tests/cyclonedds-loopback.xml), ping
     without a rate: the next ping goes out when the pong is in, one sample
     in flight, like a lockstep controller. ddsperf prints half the round
     trip per 1 s window; the script doubles it and takes the median of the
     windows after the first;
  2. pamhild --mode lockstep --rate 1000 and examples/pamhil-pid (set point
     0.8 m, --reset, --duration plant seconds, --json) with one period per
     StepRequest (--rate 1000) and with ten (--rate 100). The controller
     times every step of its control loop, StepRequest written -> its
     PlantState (or StepReply) in hand, and its loop's wall time.

Setups (the same for ddsperf and for pamhild + controller):
  free    nothing pinned but what pamhild pins itself (RT thread on --cpu,
          its DDS threads on the comms core 0);
  core0   the controller and both ddsperf processes on pamhild's comms core
          (taskset -c 0): the two processes hand over on one core, where a
          hand-off costs a context switch, not a cross-core wake-up;
  fifo    core0, and SCHED_FIFO --fifo for pamhild's DDS threads
          (chrt -f: Cyclone's threads inherit it, the RT thread keeps its
          own), the controller (--priority) and ddsperf: a woken thread
          no longer preempts the one that woke it (root only);
  core0-rt  core0 with [rt] lockstep_thread = rt: each step handed to the RT
          thread and back through the publisher (what the DDS-thread
          stepping saves; controller runs only);
  dds-ws  core0, ddsperf only, ping on a waitset thread (pong on its
          listener): what one wake-up from DDS's receive thread to an
          application thread adds to a round trip.

Printed per round and setup, and as the median over the rounds: the
lockstep round trip p50 / p99 over ddsperf's, and the real-time factors
(plant time / wall time of the control loop). Issue 11's goals: >= 20x real
time at 1 kHz with one command per period, round trip within 2x of
ddsperf's.

usage: python3 tests/bench/bench_lockstep.py [--build DIR] [--rounds N]
       [--duration S] [--domain N] [--setups free,core0,fifo,core0-rt]
       [--fifo PRIO]      (meson compile -C build bench-lockstep)
"""
import argparse
import json
import os
import re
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
ap.add_argument("--ddsperf-duration", type=float, default=5.0)
ap.add_argument("--domain", type=int, default=160)
ap.add_argument("--setups", default="free,core0,fifo,core0-rt,dds-ws")
ap.add_argument("--fifo", type=int, default=10, help="SCHED_FIFO priority of the fifo setup")
a = ap.parse_args()
setups = a.setups.split(",")
for name in setups:
    if name not in ("free", "core0", "fifo", "core0-rt", "dds-ws"):
        sys.exit(f"bench_lockstep.py: --setups: unknown setup '{name}' (free, core0, fifo, core0-rt, dds-ws)")
if a.rounds < 1:
    sys.exit("bench_lockstep.py: --rounds must be >= 1")
if "fifo" in setups and os.geteuid() != 0:
    print("bench_lockstep.py: not root: no SCHED_FIFO, the fifo setup is left out", flush=True)
    setups.remove("fifo")
os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.join(top, "tests", "cyclonedds-loopback.xml"))
pamhild = os.path.join(a.build, "server", "pamhild", "pamhild")
pid_exe = os.path.join(a.build, "examples", "pamhil-pid")


def median(v):
    v = sorted(x for x in v if x == x)
    if not v:
        return float("nan")
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])


def pin(setup):
    """the controller's and ddsperf's core in this setup"""
    return [] if setup == "free" else ["taskset", "-c", "0"]


def run_ddsperf(setup):
    """ping-pong, one in flight: per 1 s window the round trip p50 / p99 [us] and round trips"""
    fifo = ["chrt", "-f", str(a.fifo)] if setup == "fifo" else []
    base = pin(setup) + fifo + ["ddsperf", "-i", str(a.domain)]
    pong = subprocess.Popen(base + ["-D", f"{a.ddsperf_duration + 3:g}", "pong"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        time.sleep(0.5)
        mode = ["waitset"] if setup == "dds-ws" else []
        out = subprocess.run(base + ["-D", f"{a.ddsperf_duration:g}", "ping"] + mode, capture_output=True,
                             text=True).stdout
    finally:
        pong.send_signal(signal.SIGINT)
        pong.wait(30)
    p50, p99, cnt = [], [], []
    for line in out.splitlines():
        m = re.search(r"50% ([\d.]+)us 90% [\d.]+us 99% ([\d.]+)us .*cnt (\d+)", line)
        if m:
            p50.append(2 * float(m.group(1)))
            p99.append(2 * float(m.group(2)))
            cnt.append(int(m.group(3)))
    if len(p50) > 1:  # the first window holds the discovery
        p50, p99, cnt = p50[1:], p99[1:], cnt[1:]
    return {"p50": median(p50), "p99": median(p99), "per_s": median(cnt)}


def start_server(setup):
    cmd = [pamhild, "--mode", "lockstep", "--rate", "1000", "--domain", str(a.domain)]
    if setup == "fifo":
        cmd = ["chrt", "-f", str(a.fifo)] + cmd
    if setup == "core0-rt":
        cmd += ["--set", "rt.lockstep_thread=rt"]
    srv = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    err = []
    while time.monotonic() - t0 < 20:
        line = srv.stderr.readline()
        if not line:
            break
        err.append(line)
        if "serving rig" in line:
            return srv
    srv.kill()
    sys.exit("bench_lockstep.py: pamhild did not start:\n" + "".join(err))


def run_pid(setup, rate):
    cmd = pin(setup) + [pid_exe, "0.8", "--domain", str(a.domain), "--reset", "--duration", f"{a.duration:g}",
                        "--rate", f"{rate:g}", "--json"]
    if setup == "fifo":  # set by the controller itself, before DDS starts its threads
        cmd += ["--priority", str(a.fifo)]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if out.returncode != 0:
        sys.exit(f"bench_lockstep.py: pamhil-pid --rate {rate:g} failed ({out.returncode}): {out.stderr}")
    return json.loads(out.stdout)


def run_lockstep(setup):
    srv = start_server(setup)
    try:
        r1000 = run_pid(setup, 1000)
        r100 = run_pid(setup, 100)
    finally:
        srv.send_signal(signal.SIGTERM)
        srv.communicate(timeout=30)
    return r1000, r100


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


print(f"{a.rounds} rounds of the setups {', '.join(setups)}: ddsperf ping / pong ({a.ddsperf_duration:g} s), then "
      f"pamhild --mode lockstep --rate 1000 with pamhil-pid for {a.duration:g} s of plant time at --rate 1000 "
      f"(1 period per step) and --rate 100 (10); domain {a.domain}", flush=True)
print(f"{'round':>5} {'setup':>8} | {'dds p50':>7} {'p99':>6} | {'ls p50':>6} {'p99':>6} | {'ratio p50':>9} {'p99':>5} | "
      f"{'x real time':>11} {'@100 Hz':>7} | {'@100 p50':>8}", flush=True)
rows = {s: [] for s in setups}
NAN = float("nan")
NO_RUN = {"step_rtt_p50_us": NAN, "step_rtt_p99_us": NAN, "real_time_factor": NAN, "tripped_states": 0}
for rnd in range(1, a.rounds + 1):
    for setup in setups:
        dds = run_ddsperf(setup) if setup != "core0-rt" else None
        r1000, r100 = run_lockstep(setup) if setup != "dds-ws" else (NO_RUN, NO_RUN)
        row = {"dds": dds, "r1000": r1000, "r100": r100}
        rows[setup].append(row)
        d50, d99 = (dds["p50"], dds["p99"]) if dds else (float("nan"), float("nan"))
        print(f"{rnd:>5} {setup:>8} | {d50:>7.1f} {d99:>6.1f} | {r1000['step_rtt_p50_us']:>6.0f} "
              f"{r1000['step_rtt_p99_us']:>6.0f} | {r1000['step_rtt_p50_us'] / d50:>9.2f} "
              f"{r1000['step_rtt_p99_us'] / d99:>5.2f} | {r1000['real_time_factor']:>11.1f} "
              f"{r100['real_time_factor']:>7.1f} | {r100['step_rtt_p50_us']:>8.0f}", flush=True)
        for r in (r1000, r100):
            if r["tripped_states"]:
                print(f"      note: {r['tripped_states']} tripped states", flush=True)

print()
print(f"machine: {cpu_model()}, {os.cpu_count()} cpus, {os.uname().release}; load average now "
      f"{os.getloadavg()[0]:.2f}")
print("median over the rounds:")
print(f"{'setup':>8} | {'ddsperf RTT p50':>15} {'p99':>5} | {'lockstep RTT p50':>16} {'p99':>5} | "
      f"{'ratio p50':>9} {'p99':>5} | {'x real time, 1 kHz':>18} {'= per step':>10} | {'100 Hz (10 per step)':>20}")
for setup in setups:
    rs = rows[setup]
    d50 = median([r["dds"]["p50"] for r in rs if r["dds"]])
    d99 = median([r["dds"]["p99"] for r in rs if r["dds"]])
    l50 = median([r["r1000"]["step_rtt_p50_us"] for r in rs])
    l99 = median([r["r1000"]["step_rtt_p99_us"] for r in rs])
    q50 = median([r["r1000"]["step_rtt_p50_us"] / r["dds"]["p50"] for r in rs if r["dds"]])
    q99 = median([r["r1000"]["step_rtt_p99_us"] / r["dds"]["p99"] for r in rs if r["dds"]])
    rtf = median([r["r1000"]["real_time_factor"] for r in rs])  # at 1 kHz: 1 ms of plant per step
    print(f"{setup:>8} | {d50:>12.1f} us {d99:>5.0f} | {l50:>13.0f} us {l99:>5.0f} | {q50:>9.2f} {q99:>5.2f} | "
          f"{rtf:>17.1f}x {1e3 / rtf:>7.1f} us | {median([r['r100']['real_time_factor'] for r in rs]):>19.1f}x")
print("goals (issue 11): round trip ratio p50 <= 2; >= 20x real time at 1 kHz with one command per period")
