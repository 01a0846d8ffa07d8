#!/usr/bin/env python3
"""bench_server.py - pamhild's timing against baselines measured in the same
run on the same machine (a benchmark, not a test: it asserts nothing, it
prints ratios; docs/benchmarks.md records them).

  1. cyclictest at the same rate, priority and core: the machine's own wake
     latency, the floor for any RT loop here;
  2. pamhild for the same duration, with a controller streaming commands:
     its wake latency (ServerStatus) as a ratio to cyclictest's p50/p99/max;
  3. ddsperf ping-pong on loopback at the same rate: the DDS round trip floor;
  4. the round trip ValveCommand -> the first PlantState that reflects it
     (pamhil_testclient roundtrip), against one period + 1.5 x ddsperf's.

usage: sudo python3 tests/bench/bench_server.py [--rate HZ] [--duration S]
       [--cpu N] [--priority N] [--build DIR]   (needs root for SCHED_FIFO)
"""
import argparse
import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.abspath(os.path.join(here, "..", ".."))
ap = argparse.ArgumentParser()
ap.add_argument("--rate", type=float, default=1000.0)
ap.add_argument("--duration", type=float, default=20.0)
ap.add_argument("--cpu", type=int, default=1)
ap.add_argument("--priority", type=int, default=80)
ap.add_argument("--build", default=os.path.join(top, "build"))
ap.add_argument("--domain", type=int, default=77)
a = ap.parse_args()
os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.join(top, "tests", "cyclonedds-loopback.xml"))
period_us = 1e6 / a.rate
tmp = tempfile.mkdtemp(prefix="pamhil-bench-")


def pct(sorted_vals, q):
    if not sorted_vals:
        return float("nan")
    i = min(len(sorted_vals) - 1, int(q * len(sorted_vals)))
    return sorted_vals[i]


def hist_pct(hist, q):
    total = sum(hist.values())
    seen = 0
    for us in sorted(hist):
        seen += hist[us]
        if seen >= q * total:
            return float(us)
    return float("nan")


# 1. cyclictest
print(f"== cyclictest -m -p {a.priority} -i {period_us:.0f} -a {a.cpu} -D {a.duration:g}", flush=True)
out = subprocess.run(["cyclictest", "-m", "-p", str(a.priority), "-i", str(int(period_us)), "-a", str(a.cpu),
                      "-t", "1", "-D", f"{a.duration:g}", "-q", "-h", "20000"],
                     capture_output=True, text=True).stdout
hist = {}
for line in out.splitlines():
    m = re.match(r"^(\d{6}) (\d+)", line)
    if m and int(m.group(2)):
        hist[int(m.group(1))] = int(m.group(2))
ct_max = float(re.search(r"# Max Latencies: (\d+)", out).group(1))
ct = {"p50": hist_pct(hist, 0.5), "p99": hist_pct(hist, 0.99), "max": ct_max}

# 2. pamhild + a streaming controller (the round-trip client also gives 4.)
print(f"== pamhild --rate {a.rate:g} --priority {a.priority} --cpu {a.cpu} for {a.duration:g} s", flush=True)
srv = subprocess.Popen([os.path.join(a.build, "server", "pamhild"), "--domain", str(a.domain), "--rate", str(a.rate),
                        "--priority", str(a.priority), "--cpu", str(a.cpu), "--quiet",
                        "--set", "safety.watchdog_enabled=false"])
time.sleep(1.0)
rt_file = os.path.join(tmp, "roundtrip.txt")
n_rt = int(a.duration * 200)  # one command every ~5 ms
subprocess.run([os.path.join(a.build, "tests", "integration", "pamhil_testclient"), "--domain", str(a.domain),
                "roundtrip", str(n_rt), rt_file], check=True)
st = json.loads(subprocess.run([os.path.join(a.build, "server", "pamctl", "pamctl"), "--domain", str(a.domain),
                                "status", "--json"], capture_output=True, text=True, check=True).stdout)
srv.send_signal(signal.SIGTERM)
srv.wait(30)
wl = st["wake_latency_us"]
rt = sorted(int(x) / 1e3 for x in open(rt_file).read().split())

# 3. ddsperf ping-pong at the same rate (it prints half the round trip)
print(f"== ddsperf ping {a.rate:g}Hz / pong for {a.duration:g} s", flush=True)
pong = subprocess.Popen(["ddsperf", "-D", f"{a.duration + 3:g}", "pong"], stdout=subprocess.DEVNULL,
                        stderr=subprocess.DEVNULL)
time.sleep(0.5)
ping = subprocess.run(["ddsperf", "-D", f"{a.duration:g}", "ping", f"{a.rate:g}Hz"],
                      capture_output=True, text=True).stdout
pong.wait(30)
meds, p99s = [], []
for line in ping.splitlines():
    m = re.search(r"50% ([\d.]+)us 90% [\d.]+us 99% ([\d.]+)us", line)
    if m:
        meds.append(float(m.group(1)))
        p99s.append(float(m.group(2)))
meds.sort()
p99s.sort()
dds_rtt = {"p50": 2 * pct(meds, 0.5), "p99": 2 * pct(p99s, 0.5)}  # per-second windows: their median

print()
print(f"machine: {os.uname().release}, {os.cpu_count()} cpus; {a.rate:g} Hz, priority {a.priority}, cpu {a.cpu}, "
      f"{a.duration:g} s each; pamhild periods {st['periods']}, overruns {st['overruns']}")
print(f"{'wake latency [us]':24} {'cyclictest':>11} {'pamhild':>9} {'ratio':>7}")
for k in ("p50", "p99", "max"):
    print(f"{k:24} {ct[k]:>11.1f} {wl[k]:>9.1f} {wl[k] / ct[k]:>7.2f}")
print(f"pamhild compute [us]     p50 {st['compute_us']['p50']:.1f}  p99 {st['compute_us']['p99']:.1f}  "
      f"max {st['compute_us']['max']:.1f}")
print()
bound = period_us + 1.5 * dds_rtt["p50"]
bound99 = period_us + 1.5 * dds_rtt["p99"]
print(f"{'round trip [us]':24} {'ddsperf RTT':>11} {'pamhil':>9} {'bound':>9} {'ratio':>7}")
print(f"{'p50':24} {dds_rtt['p50']:>11.1f} {pct(rt, 0.5):>9.1f} {bound:>9.1f} {pct(rt, 0.5) / bound:>7.2f}")
print(f"{'p99':24} {dds_rtt['p99']:>11.1f} {pct(rt, 0.99):>9.1f} {bound99:>9.1f} {pct(rt, 0.99) / bound99:>7.2f}")
print(f"round trips measured: {len(rt)} of {n_rt}; bound = one period ({period_us:.0f} us) + 1.5 x ddsperf RTT")
print(f"targets (issue 3): wake p99 ratio <= 1.2; round trip ratio <= 1.0")
