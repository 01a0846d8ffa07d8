#!/usr/bin/env python3
"""bench_mcap.py - what a recording costs pamhild, CSV against MCAP, at
1 kHz and 10 kHz (a benchmark, not a test: it asserts nothing, it prints
figures; docs/benchmarks.md records them).

Per rate, --rounds rounds; in each, pamhild (sim) runs `pamctl scenario
lift-lower` twice, once recording CSV and once MCAP (every channel), in
turn, so that the host's noisy stretches fall on both alike:
  - bytes per period of each file (the MCAP file: the PlantStates, the
    applied ValveCommands of the 200 Hz controller, the 10 Hz ServerStatus);
  - the publisher thread's CPU time per period in that run
    (/proc/PID/task/TID/schedstat of "pamhil-pub": DDS writes and the
    recording together; its difference between the runs is the recorders'
    difference, within the host's noise);
then `bench_recorder` (tests/bench/bench_recorder.c) writes the CSV run's
periods again both ways in one process, fastest of --repeat passes: the
recorders' own CPU per period without DDS or the host's stalls, and the
black box's copy per period. Summary: medians over the rounds.

usage: python3 tests/bench/bench_mcap.py [--rates 1000,10000] [--rounds N]
       [--build DIR] [--domain N]
"""
import argparse
import json
import os
import re
import signal
import statistics
import subprocess
import tempfile
import time

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.abspath(os.path.join(here, "..", ".."))
ap = argparse.ArgumentParser()
ap.add_argument("--rates", default="1000,10000")
ap.add_argument("--rounds", type=int, default=3)
ap.add_argument("--repeat", type=int, default=5)
ap.add_argument("--build", default=os.path.join(top, "build"))
ap.add_argument("--domain", type=int, default=78)
a = ap.parse_args()
os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.join(top, "tests", "cyclonedds-loopback.xml"))
pamhild = os.path.join(a.build, "server", "pamhild", "pamhild")
pamctl = os.path.join(a.build, "server", "pamctl", "pamctl")
bench_recorder = os.path.join(a.build, "tests", "bench", "bench_recorder")
tmp = tempfile.mkdtemp(prefix="pamhil-bench-mcap-")


def thread_ns(pid, name):
    """CPU time (ns) of pid's thread called name, 0 if none"""
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            if open(f"/proc/{pid}/task/{tid}/comm").read().strip() == name:
                return int(open(f"/proc/{pid}/task/{tid}/schedstat").read().split()[0])
        except OSError:
            pass
    return 0


def one_run(rate, path):
    log = open(os.path.join(tmp, "pamhild.log"), "w+")
    p = subprocess.Popen([pamhild, "--domain", str(a.domain), "--rate", str(rate), "--record", path,
                          "--set", "safety.watchdog_timeout_s=5"], stderr=log, stdout=log)
    ctl = [pamctl, "--domain", str(a.domain), "--timeout", "20"]
    subprocess.run(ctl + ["status"], capture_output=True, timeout=60)
    subprocess.run(ctl + ["scenario", "lift-lower", "--json"], capture_output=True, timeout=300)
    pub = thread_ns(p.pid, "pamhil-pub")
    p.send_signal(signal.SIGTERM)
    p.wait(60)
    log.close()
    text = open(os.path.join(tmp, "pamhild.log")).read()
    m = re.search(r"(\d+) periods, (\d+) overruns", text)
    periods = int(m.group(1)) if m else 0
    return {"pub_ns_per_period": pub / max(periods, 1), "bytes_per_period": os.path.getsize(path) / max(periods, 1),
            "periods": periods, "overruns": int(m.group(2)) if m else -1}


for rate in (int(float(r)) for r in a.rates.split(",")):
    runs = {"csv": [], "mcap": []}
    offline = []
    for k in range(a.rounds):
        for kind in ("csv", "mcap"):
            path = os.path.join(tmp, f"rec-{rate}-{k}.{kind}")
            runs[kind].append(one_run(rate, path))
            if kind == "csv":
                r = subprocess.run([bench_recorder, path, "--repeat", str(a.repeat), "--out", tmp],
                                   capture_output=True, text=True, timeout=600)
                offline.append(json.loads(r.stdout))
            os.unlink(path)
    med = {k: {f: statistics.median(r[f] for r in v) for f in v[0]} for k, v in runs.items()}
    off = {f: statistics.median(o[f] for o in offline) for f in offline[0]}
    print(f"\n{rate} Hz: {a.rounds} rounds, lift-lower in sim ({med['csv']['periods']:.0f} periods a run)")
    print("in pamhild (median over the rounds):")
    for k in ("csv", "mcap"):
        print(f"  {k:<5} {med[k]['bytes_per_period']:7.1f} bytes/period, publisher thread "
              f"{med[k]['pub_ns_per_period'] / 1e3:6.2f} us/period = {med[k]['pub_ns_per_period'] * rate / 1e7:5.2f} % "
              f"of a core, overruns {med[k]['overruns']:.0f}")
    print(f"  MCAP / CSV: bytes {med['mcap']['bytes_per_period'] / med['csv']['bytes_per_period']:.2f}, "
          f"publisher CPU {med['mcap']['pub_ns_per_period'] / med['csv']['pub_ns_per_period']:.2f}")
    print("the recorders alone (bench_recorder on the CSV run's periods, fastest pass):")
    for k in ("csv", "mcap"):
        ns = off[f"{k}_ns_per_period"]
        print(f"  {k:<5} {ns / 1e3:6.2f} us/period = {ns * rate / 1e7:5.2f} % of a core at {rate} Hz, "
              f"{off[f'{k}_bytes_per_period']:6.1f} bytes/period (PlantState only)")
    print(f"  MCAP / CSV: CPU {off['mcap_ns_per_period'] / off['csv_ns_per_period']:.2f}, bytes "
          f"{off['mcap_bytes_per_period'] / off['csv_bytes_per_period']:.2f}; of MCAP's: JSON "
          f"{off['json_ns_per_period'] / 1e3:.2f} us ({off['json_bytes_per_period']:.0f} bytes before zstd)")
    print(f"  black box copy: {off['blackbox_put_ns_per_period'] / 1e3:.3f} us/period")
