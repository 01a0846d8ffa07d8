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

The host of this VM stalls for ms at times, in bursts that come and go over
tens of seconds, so one long cyclictest followed by one long pamhild can
compare a quiet minute with a noisy one. The run is therefore split into
--rounds rounds, each running 1-3 for duration/rounds s back to back; every
round's ratios are printed, and the summary is the median over the rounds
(cyclictest's histograms and the round trips are also pooled). A second
cyclictest, one priority below pamhild on its core, runs beside pamhild in
each round: the same noise at the same time, a second baseline.

usage: sudo python3 tests/bench/bench_server.py [--rate HZ] [--duration S]
       [--rounds N] [--cpu N] [--priority N] [--build DIR]   (root: SCHED_FIFO)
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
ap.add_argument("--rounds", type=int, default=5)
a = ap.parse_args()
if a.rounds < 1 or a.duration / a.rounds < 2:
    sys.exit("bench_server.py: --rounds must be >= 1 with at least 2 s per round (duration / rounds)")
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


def cyclictest_cmd(dur, prio):
    return ["cyclictest", "-m", "-p", str(prio), "-i", str(int(period_us)), "-a", str(a.cpu),
            "-t", "1", "-D", f"{dur:g}", "-q", "-h", "20000"]


def parse_cyclictest(out):
    hist = {}
    for line in out.splitlines():
        m = re.match(r"^(\d{6}) (\d+)", line)
        if m and int(m.group(2)):
            hist[int(m.group(1))] = int(m.group(2))
    ct_max = float(re.search(r"# Max Latencies: (\d+)", out).group(1))
    return hist, {"p50": hist_pct(hist, 0.5), "p99": hist_pct(hist, 0.99), "max": ct_max}


def run_cyclictest(dur):
    return parse_cyclictest(subprocess.run(cyclictest_cmd(dur, a.priority), capture_output=True, text=True).stdout)


def run_pamhild(dur, rnd):
    """pamhild + a streaming controller (the round-trip client): ServerStatus and round trips [us]."""
    srv = subprocess.Popen([os.path.join(a.build, "server", "pamhild", "pamhild"), "--domain", str(a.domain),
                            "--rate", str(a.rate), "--priority", str(a.priority), "--cpu", str(a.cpu), "--quiet",
                            "--set", "safety.watchdog_enabled=false"])
    beside = None
    try:
        time.sleep(1.0)
        # the same host noise at the same time: cyclictest one priority below, same core
        beside = subprocess.Popen(cyclictest_cmd(dur, a.priority - 1), stdout=subprocess.PIPE, text=True)
        rt_file = os.path.join(tmp, f"roundtrip-{rnd}.txt")
        n_rt = int(dur * 200)  # one command every ~5 ms
        subprocess.run([os.path.join(a.build, "tests", "integration", "pamhil_testclient"), "--domain",
                        str(a.domain), "roundtrip", str(n_rt), rt_file], check=True)
        st = json.loads(subprocess.run([os.path.join(a.build, "server", "pamctl", "pamctl"), "--domain",
                                        str(a.domain), "status", "--json"],
                                       capture_output=True, text=True, check=True).stdout)
    finally:
        srv.send_signal(signal.SIGTERM)
        srv.wait(30)
        if beside is not None:
            out_beside = beside.communicate(timeout=dur + 30)[0]
    return st, [int(x) / 1e3 for x in open(rt_file).read().split()], n_rt, parse_cyclictest(out_beside)[1]


def run_ddsperf(dur):
    """ddsperf ping-pong at the same rate; it prints half the round trip per 1 s window."""
    pong = subprocess.Popen(["ddsperf", "-D", f"{dur + 3:g}", "pong"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    time.sleep(0.5)
    ping = subprocess.run(["ddsperf", "-D", f"{dur:g}", "ping", f"{a.rate:g}Hz"],
                          capture_output=True, text=True).stdout
    pong.wait(30)
    meds, p99s = [], []
    for line in ping.splitlines():
        m = re.search(r"50% ([\d.]+)us 90% [\d.]+us 99% ([\d.]+)us", line)
        if m:
            meds.append(float(m.group(1)))
            p99s.append(float(m.group(2)))
    return meds, p99s


def median(v):
    v = sorted(v)
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])


dur = a.duration / a.rounds
print(f"{a.rounds} rounds of {dur:g} s: cyclictest -m -p {a.priority} -i {period_us:.0f} -a {a.cpu}, then pamhild "
      f"--rate {a.rate:g} --priority {a.priority} --cpu {a.cpu} with a streaming controller, then ddsperf "
      f"ping {a.rate:g}Hz / pong", flush=True)
pool_hist, pool_rt, all_meds, all_p99s = {}, [], [], []
rounds = []
n_rt_total = periods = overruns = 0
print(f"{'round':>5} {'ct p50':>7} {'ct p99':>7} {'ct max':>8} | {'pamhild p50':>11} {'p99':>7} {'max':>8} | "
      f"{'ratio p50':>9} {'p99':>5} {'max':>5} | {'rt p50':>7} {'rt p99':>7} {'dds rtt':>7} | {'ratio p50':>9} "
      f"{'p99':>5} | overruns", flush=True)
for rnd in range(1, a.rounds + 1):
    hist, ct = run_cyclictest(dur)
    st, rt, n_rt, ctb = run_pamhild(dur, rnd)
    meds, p99s = run_ddsperf(dur)
    for us, n in hist.items():
        pool_hist[us] = pool_hist.get(us, 0) + n
    pool_rt += rt
    all_meds += meds
    all_p99s += p99s
    n_rt_total += n_rt
    periods += st["periods"]
    overruns += st["overruns"]
    wl = st["wake_latency_us"]
    rts = sorted(rt)
    rtt = {"p50": 2 * median(meds), "p99": 2 * median(p99s)}
    r = {"wake": {k: wl[k] / ct[k] for k in ("p50", "p99", "max")},
         "beside": {k: wl[k] / ctb[k] for k in ("p50", "p99", "max")},
         "rt": {"p50": pct(rts, 0.5) / (period_us + 1.5 * rtt["p50"]),
                "p99": pct(rts, 0.99) / (period_us + 1.5 * rtt["p99"])}}
    rounds.append(r)
    print(f"{rnd:>5} {ct['p50']:>7.1f} {ct['p99']:>7.1f} {ct['max']:>8.0f} | {wl['p50']:>11.1f} {wl['p99']:>7.1f} "
          f"{wl['max']:>8.0f} | {r['wake']['p50']:>9.2f} {r['wake']['p99']:>5.2f} {r['wake']['max']:>5.2f} | "
          f"{pct(rts, 0.5):>7.0f} {pct(rts, 0.99):>7.0f} {rtt['p50']:>7.0f} | {r['rt']['p50']:>9.2f} "
          f"{r['rt']['p99']:>5.2f} | {st['overruns']}", flush=True)
    print(f"{'':>5} cyclictest beside pamhild (priority {a.priority - 1}): p50 {ctb['p50']:.1f} p99 {ctb['p99']:.1f} "
          f"max {ctb['max']:.0f} us; pamhild / it: p50 {r['beside']['p50']:.2f} p99 {r['beside']['p99']:.2f} "
          f"max {r['beside']['max']:.2f}", flush=True)

ct = {"p50": hist_pct(pool_hist, 0.5), "p99": hist_pct(pool_hist, 0.99)}
rt = sorted(pool_rt)
rtt = {"p50": 2 * median(all_meds), "p99": 2 * median(all_p99s)}
print()
print(f"machine: {os.uname().release}, {os.cpu_count()} cpus; {a.rate:g} Hz, priority {a.priority}, cpu {a.cpu}, "
      f"{a.rounds} x {dur:g} s; pamhild periods {periods}, overruns {overruns}")
print(f"pooled cyclictest: p50 {ct['p50']:.1f} us, p99 {ct['p99']:.1f} us; pooled round trip: p50 {pct(rt, 0.5):.0f} us, "
      f"p99 {pct(rt, 0.99):.0f} us ({len(rt)} of {n_rt_total}); ddsperf RTT p50 {rtt['p50']:.0f} us, p99 {rtt['p99']:.0f} us")
print(f"median over the rounds: wake latency / cyclictest  p50 {median([r['wake']['p50'] for r in rounds]):.2f}  "
      f"p99 {median([r['wake']['p99'] for r in rounds]):.2f}  max {median([r['wake']['max'] for r in rounds]):.2f}")
print(f"median over the rounds: wake latency / cyclictest beside it  "
      f"p50 {median([r['beside']['p50'] for r in rounds]):.2f}  p99 {median([r['beside']['p99'] for r in rounds]):.2f}  "
      f"max {median([r['beside']['max'] for r in rounds]):.2f}")
print(f"median over the rounds: round trip / (one period + 1.5 x ddsperf RTT)  "
      f"p50 {median([r['rt']['p50'] for r in rounds]):.2f}  p99 {median([r['rt']['p99'] for r in rounds]):.2f}")
print("targets (issue 3): wake p99 ratio <= 1.2; round trip ratio <= 1.0")
