#!/usr/bin/env python3
"""bench_lockstep.py - how fast a controller can step pamhild in lockstep,
against DDS's own round trip measured in the same run (a benchmark, not a
test: it asserts nothing, it prints ratios; docs/benchmarks.md records them).

Each round, back to back on the same domain:
  1. ddsperf ping / pong on loopback (tests/cyclonedds-loopback.xml), ping
     without a rate: the next ping goes out when the pong is in, one sample
     in flight, like a lockstep controller. ddsperf prints half the round
     trip per 1 s window; the script doubles it and takes the median of the
     windows;
  2. pamhild --mode lockstep --rate 1000 and examples/pamhil-pid (set point
     0.8 m, --reset, --duration plant seconds, --json) with one period per
     StepRequest (--rate 1000) and with ten (--rate 100). The controller
     times every step of its control loop, StepRequest written -> its
     StepReply / last PlantState in hand, and its loop's wall time.

Printed per round and as the median over the rounds: the lockstep round
trip p50 / p99 over ddsperf's, and the real-time factors (plant time / wall
time of the control loop). Issue 11's goals: >= 20x real time at 1 kHz with
one command per period, round trip within 2x of ddsperf's.

usage: python3 tests/bench/bench_lockstep.py [--build DIR] [--rounds N]
       [--duration S] [--domain N] [--cpu N] [--priority N]
(as root pamhild's RT thread gets SCHED_FIFO on --cpu, as it would in use)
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
ap.add_argument("--cpu", type=int, default=1)
ap.add_argument("--priority", type=int, default=80)
a = ap.parse_args()
if a.rounds < 1:
    sys.exit("bench_lockstep.py: --rounds must be >= 1")
os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.join(top, "tests", "cyclonedds-loopback.xml"))
pamhild = os.path.join(a.build, "server", "pamhild", "pamhild")
pid_exe = os.path.join(a.build, "examples", "pamhil-pid")


def median(v):
    v = sorted(x for x in v if x == x)
    if not v:
        return float("nan")
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])


def run_ddsperf():
    """ping-pong, one in flight: per 1 s window the round trip p50 / p99 [us] and round trips"""
    base = ["ddsperf", "-i", str(a.domain)]
    pong = subprocess.Popen(base + ["-D", f"{a.ddsperf_duration + 3:g}", "pong"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        time.sleep(0.5)
        out = subprocess.run(base + ["-D", f"{a.ddsperf_duration:g}", "ping"], capture_output=True,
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
    # the first window holds discovery: drop it when there are others
    if len(p50) > 1:
        p50, p99, cnt = p50[1:], p99[1:], cnt[1:]
    return {"p50": median(p50), "p99": median(p99), "per_s": median(cnt)}


def start_server():
    srv = subprocess.Popen([pamhild, "--mode", "lockstep", "--rate", "1000", "--domain", str(a.domain),
                            "--cpu", str(a.cpu), "--priority", str(a.priority)],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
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


def run_pid(rate):
    out = subprocess.run([pid_exe, "0.8", "--domain", str(a.domain), "--reset", "--duration", f"{a.duration:g}",
                          "--rate", f"{rate:g}", "--json"], capture_output=True, text=True, timeout=600)
    if out.returncode != 0:
        sys.exit(f"bench_lockstep.py: pamhil-pid --rate {rate:g} failed ({out.returncode}): {out.stderr}")
    return json.loads(out.stdout)


def run_lockstep():
    srv = start_server()
    try:
        r1000 = run_pid(1000)
        r100 = run_pid(100)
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


print(f"{a.rounds} rounds: ddsperf ping / pong ({a.ddsperf_duration:g} s), then pamhild --mode lockstep --rate 1000 "
      f"--cpu {a.cpu} --priority {a.priority} with pamhil-pid for {a.duration:g} s of plant time at --rate 1000 "
      f"(1 period per step) and --rate 100 (10); domain {a.domain}", flush=True)
print(f"{'round':>5} | {'dds p50':>7} {'p99':>6} | {'ls p50':>6} {'p99':>6} | {'ratio p50':>9} {'p99':>5} | "
      f"{'x real time':>11} {'@100 Hz':>7} | {'@100 p50':>8}", flush=True)
rows = []
for rnd in range(1, a.rounds + 1):
    dds = run_ddsperf()
    r1000, r100 = run_lockstep()
    row = {"dds": dds, "r1000": r1000, "r100": r100,
           "ratio_p50": r1000["step_rtt_p50_us"] / dds["p50"], "ratio_p99": r1000["step_rtt_p99_us"] / dds["p99"]}
    rows.append(row)
    print(f"{rnd:>5} | {dds['p50']:>7.1f} {dds['p99']:>6.1f} | {r1000['step_rtt_p50_us']:>6.0f} "
          f"{r1000['step_rtt_p99_us']:>6.0f} | {row['ratio_p50']:>9.2f} {row['ratio_p99']:>5.2f} | "
          f"{r1000['real_time_factor']:>11.1f} {r100['real_time_factor']:>7.1f} | {r100['step_rtt_p50_us']:>8.0f}",
          flush=True)
    if r1000["states_missing"] or r1000["tripped_states"]:
        print(f"      note: {r1000['states_missing']} states missing, {r1000['tripped_states']} tripped", flush=True)

print()
print(f"machine: {cpu_model()}, {os.cpu_count()} cpus, {os.uname().release}; load average "
      f"{os.getloadavg()[0]:.2f}")
print(f"ddsperf ping-pong round trip: p50 {median([r['dds']['p50'] for r in rows]):.1f} us, "
      f"p99 {median([r['dds']['p99'] for r in rows]):.1f} us, {median([r['dds']['per_s'] for r in rows]):.0f} "
      f"round trips/s (median of the rounds)")
print(f"lockstep step round trip, 1 period per step: p50 "
      f"{median([r['r1000']['step_rtt_p50_us'] for r in rows]):.0f} us, p99 "
      f"{median([r['r1000']['step_rtt_p99_us'] for r in rows]):.0f} us; 10 periods per step: p50 "
      f"{median([r['r100']['step_rtt_p50_us'] for r in rows]):.0f} us")
print(f"median over the rounds: lockstep round trip / ddsperf's  p50 {median([r['ratio_p50'] for r in rows]):.2f}  "
      f"p99 {median([r['ratio_p99'] for r in rows]):.2f}")
print(f"median over the rounds: real-time factor  1 kHz, 1 period per step "
      f"{median([r['r1000']['real_time_factor'] for r in rows]):.1f}x;  100 Hz controller, 10 periods per step "
      f"{median([r['r100']['real_time_factor'] for r in rows]):.1f}x")
print("goals (issue 11): round trip ratio p50 <= 2; >= 20x real time at 1 kHz with one command per period")
