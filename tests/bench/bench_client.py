#!/usr/bin/env python3
"""bench_client.py - meson compile -C build bench-client: the installed-style
lockstep PID (tests/client/client_pid.c, built after `meson install
--destdir` with pkg-config only) at 1 kHz, one command a period, against
ddsperf's ping-pong round trip measured in the same run (a benchmark, not a
test: it asserts nothing, it prints ratios; docs/benchmarks.md records them).

Per round: ddsperf ping / pong on loopback (one sample in flight, as a
lockstep controller; ddsperf prints half the round trip), then a lockstep
pamhild and the PID with each hand-off variant of libpamhil-client:
  step       pamhil_client_step_with, the caller woken by a futex from the
             listener (PAMHIL_CLIENT_SPIN_US=0)
  step-spin  the same, the caller spinning SPIN us before it sleeps
  listener   pamhil_client_run_lockstep: the loop on the receive thread
  example    examples/pamhil-pid (its own DDS session, its loop in a listener):
             the baseline of the same machine and minute
Printed: the real-time factor and the step round trip p50 / p99, and the
p50 over ddsperf's p50 (goal <= 1.5) and the real-time factor (goal >= 25).

  bench_client.py [--build DIR] [--rounds N] [--periods N] [--spin-us US] [--domain N]"""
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
sys.path.insert(0, os.path.join(top, "tests", "client"))
from installed import build_installed  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--build", default=os.path.join(top, "build"))
ap.add_argument("--meson", default="meson")
ap.add_argument("--rounds", type=int, default=3)
ap.add_argument("--periods", type=int, default=10000)
ap.add_argument("--spin-us", type=float, default=30.0)
ap.add_argument("--ddsperf-duration", type=float, default=5.0)
ap.add_argument("--domain", type=int, default=163)
a = ap.parse_args()
os.environ.setdefault("CYCLONEDDS_URI", "file://" + os.path.join(top, "tests", "cyclonedds-loopback.xml"))
pamhild = os.path.join(a.build, "server", "pamhild", "pamhild")


def median(v):
    v = sorted(x for x in v if x == x)
    if not v:
        return float("nan")
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])


def run_ddsperf():
    """ping-pong, one in flight: the round trip p50 / p99 [us] over the 1 s windows after the first"""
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
    p50, p99 = [], []
    for line in out.splitlines():
        m = re.search(r"50% ([\d.]+)us 90% [\d.]+us 99% ([\d.]+)us", line)
        if m:
            p50.append(2 * float(m.group(1)))
            p99.append(2 * float(m.group(2)))
    if len(p50) > 1:  # the first window holds the discovery
        p50, p99 = p50[1:], p99[1:]
    return {"p50": median(p50), "p99": median(p99)}


def start_server():
    srv = subprocess.Popen([pamhild, "--mode", "lockstep", "--rate", "1000", "--domain", str(a.domain)],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while time.monotonic() - t0 < 20:
        line = srv.stderr.readline()
        if not line:
            break
        if "serving rig" in line:
            return srv
    srv.kill()
    sys.exit("bench_client.py: pamhild did not start")


VARIANTS = [("step", "step", "0"), ("step-spin", "step", f"{a.spin_us:g}"), ("listener", "listener", "0"),
            ("example", "example", "0")]
pid_example = os.path.join(a.build, "examples", "pamhil-pid")


def run_variant(exe, env, loop, spin):
    if loop == "example":
        r = subprocess.run([pid_example, "0.8", "--domain", str(a.domain), "--reset", "--duration",
                            f"{a.periods / 1000:g}", "--json"], capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            return r, None
        j = json.loads(r.stdout)
        return r, {"rtf": j["real_time_factor"], "step_p50_us": j["step_rtt_p50_us"],
                   "step_p99_us": j["step_rtt_p99_us"]}
    e = dict(env, PAMHIL_CLIENT_SPIN_US=spin)
    r = subprocess.run([exe, "--domain", str(a.domain), "--periods", str(a.periods), "--loop", loop],
                       env=e, capture_output=True, text=True, timeout=600)
    return r, json.loads(r.stdout) if r.returncode == 0 and r.stdout.strip() else None

with tempfile.TemporaryDirectory(prefix="pamhil-bench-client-") as work:
    exe, env, _ = build_installed(a.build, work, os.path.join(top, "tests", "client", "client_pid.c"), a.meson)
    rows = {name: [] for name, _, _ in VARIANTS}
    dds = []
    print(f"{a.rounds} rounds: ddsperf ping / pong ({a.ddsperf_duration:g} s), then the installed-style PID, "
          f"{a.periods} periods at 1 kHz, lockstep, per variant (spin {a.spin_us:g} us)", flush=True)
    for rnd in range(a.rounds):
        d = run_ddsperf()
        dds.append(d)
        line = [f"round {rnd + 1}: ddsperf RTT p50 {d['p50']:.1f} us p99 {d['p99']:.1f} us"]
        for name, loop, spin in VARIANTS:
            srv = start_server()
            try:
                r, res = run_variant(exe, env, loop, spin)
            finally:
                srv.send_signal(signal.SIGTERM)
                srv.wait(30)
            if res is None:
                sys.stderr.write(r.stderr)
                sys.exit(f"bench_client.py: the PID ({name}) failed")
            res["ratio"] = res["step_p50_us"] / d["p50"]
            rows[name].append(res)
            line.append(f"{name}: {res['rtf']:.1f}x, p50 {res['step_p50_us']:.1f} us ({res['ratio']:.2f}x ddsperf) "
                        f"p99 {res['step_p99_us']:.1f} us")
        print("; ".join(line), flush=True)
    dp50, dp99 = median([d["p50"] for d in dds]), median([d["p99"] for d in dds])
    print(f"median over the rounds: ddsperf RTT p50 {dp50:.1f} us, p99 {dp99:.1f} us", flush=True)
    print("| variant | real-time factor | step p50 [us] | step p99 [us] | p50 / ddsperf p50 |")
    print("|---|---|---|---|---|")
    for name, _, _ in VARIANTS:
        v = rows[name]
        print(f"| {name} | {median([x['rtf'] for x in v]):.1f}x | {median([x['step_p50_us'] for x in v]):.1f} | "
              f"{median([x['step_p99_us'] for x in v]):.1f} | {median([x['ratio'] for x in v]):.2f} |", flush=True)
