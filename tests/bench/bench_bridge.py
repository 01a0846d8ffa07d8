#!/usr/bin/env python3
"""bench_bridge.py - what pamhil-bridge costs and how late its frames are (a
benchmark, not a test: it asserts nothing; docs/benchmarks.md records it).

  1. pamhild's wake latency with the bridge and two browser clients (the web
     console in headless Chromium) attached, over the same without them:
     --rounds rounds, each a pamhild of --duration s without (the example PID
     controller only) then one with the bridge and the two consoles; the
     ratio of the ServerStatus p99 (and p50, max) per round, and the median;
  2. the bridge's CPU share (utime + stime over wall time, in % of one core)
     at 1 kHz and at 10 kHz, with one npm Foxglove client taking every
     PlantState, and with none (the DDS intake alone);
  3. the latency from the end of a period (PlantState.t_mono_ns) to the
     frame handed to the socket (the bridge's /bridge/stats latency_us, one
     window a second: the median of the windows' p50 and p99, the largest
     p99).

usage: sudo python3 tests/bench/bench_bridge.py [--build DIR] [--duration S]
       [--rounds N] [--domain N] [--port P]   (root: SCHED_FIFO for pamhild)
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
top = os.path.abspath(os.path.join(here, "..", ".."))
ap = argparse.ArgumentParser()
ap.add_argument("--build", default=os.path.join(top, "build"))
ap.add_argument("--duration", type=float, default=20.0)
ap.add_argument("--rounds", type=int, default=3)
ap.add_argument("--domain", type=int, default=219)
ap.add_argument("--port", type=int, default=18799)
a = ap.parse_args()
os.environ["PAMHIL_BUILD_ROOT"] = os.path.abspath(a.build)
sys.path.insert(0, os.path.join(top, "tests", "integration"))
from harness import PAMCTL, PID, Bridge, Server, js_ready, node  # noqa: E402

js_ready()
chromium = shutil.which("chromium")
url = f"ws://127.0.0.1:{a.port}/"


def status():
    r = subprocess.run([PAMCTL, "--domain", str(a.domain), "status", "--json"], capture_output=True, text=True,
                       timeout=30)
    return json.loads(r.stdout.strip().splitlines()[-1])


def controller():
    prio = ["--priority", "20"] if os.geteuid() == 0 else []
    return subprocess.Popen([PID, "0.6", "--domain", str(a.domain), "--duration", str(a.duration + 60)] + prio,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def one_run(rate, with_bridge):
    """pamhild at rate for --duration s; with the bridge and two consoles if asked"""
    srv = Server(["--rate", str(rate), "--quiet"], a.domain)
    srv.wait_ready()
    ctl = controller()
    br = browsers = None
    if with_bridge:
        br = Bridge(a.domain, a.port)
        br.wait_ready()
        browsers = subprocess.Popen(["node", os.path.join(top, "tests", "js", "bench_browsers.mjs"),
                                     f"http://127.0.0.1:{a.port}/", chromium, "2", str(a.duration)],
                                    stdout=subprocess.PIPE, text=True, cwd=os.path.join(top, "tests", "js"))
    time.sleep(a.duration)
    st = status()
    held = None
    if browsers is not None:
        out, _ = browsers.communicate(timeout=120)
        held = next((json.loads(ln[7:]) for ln in out.splitlines() if ln.startswith("RESULT ")), None)
    if br is not None:
        br.stop()
    ctl.terminate()
    ctl.wait()
    srv.stop()
    return st, held


def wake_rounds():
    rows = []
    for k in range(a.rounds):
        base, _ = one_run(1000, False)
        withb, held = one_run(1000, True)
        ratio = {q: withb["wake_latency_us"][q] / base["wake_latency_us"][q] for q in ("p50", "p99", "max")}
        print(f"round {k + 1}: wake p50 {base['wake_latency_us']['p50']:.1f} -> {withb['wake_latency_us']['p50']:.1f} "
              f"us, p99 {base['wake_latency_us']['p99']:.1f} -> {withb['wake_latency_us']['p99']:.1f} us "
              f"(x{ratio['p99']:.2f}), max {base['wake_latency_us']['max']:.0f} -> "
              f"{withb['wake_latency_us']['max']:.0f} us; overruns {base['overruns']} / {withb['overruns']}; "
              f"consoles held {held}", flush=True)
        rows.append(ratio)
    for q in ("p50", "p99", "max"):
        print(f"wake {q}: median ratio with / without the bridge and two consoles: "
              f"{statistics.median(r[q] for r in rows):.2f} (rounds: "
              f"{', '.join(f'{r[q]:.2f}' for r in rows)})", flush=True)


def proc_cpu_s(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def latency_line(rate, what, r):
    lat = [s["latency_us"] for s in (r or {}).get("stats", []) if s["latency_us"]["window"] > 0]
    if lat:
        p50 = statistics.median(x["p50"] for x in lat)
        p99 = statistics.median(x["p99"] for x in lat)
        print(f"{rate} Hz, {what}: end of period -> frame leaving the bridge: p50 {p50:.0f} us, p99 {p99:.0f} us "
              f"(medians of {len(lat)} one-second windows; largest p99 {max(x['p99'] for x in lat):.0f} us, "
              f"largest max {max(x['max'] for x in lat):.0f} us)", flush=True)


def cpu_share(rate, coalesce_us):
    srv = Server(["--rate", str(rate), "--quiet"], a.domain)
    srv.wait_ready()
    ctl = controller()
    br = Bridge(a.domain, a.port, ["--coalesce-us", str(coalesce_us)])
    br.wait_ready()
    # the baseline: a plain DDS reader of every PlantState (pamctl record) beside the bridge
    rec = subprocess.Popen([PAMCTL, "--domain", str(a.domain), "record", "/dev/null", "--for",
                            f"{a.duration / 2 + 4:g}s"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(2.0)
    c0, r0, t0 = br.cpu_s(), proc_cpu_s(rec.pid), time.monotonic()
    time.sleep(a.duration / 2)
    idle = (br.cpu_s() - c0) / (time.monotonic() - t0)
    reader = (proc_cpu_s(rec.pid) - r0) / (time.monotonic() - t0)
    rec.wait()
    c0, t0 = br.cpu_s(), time.monotonic()
    r = node("bench_client.mjs", url, 1, a.duration, timeout=a.duration + 60)
    full = (br.cpu_s() - c0) / (time.monotonic() - t0)
    r10 = node("bench_client.mjs", url, 1, a.duration / 2, rate // 100, timeout=a.duration + 60)
    br.stop()
    ctl.terminate()
    ctl.wait()
    srv.stop()
    got = (r or {}).get("states", 0)
    print(f"{rate} Hz, --coalesce-us {coalesce_us}: bridge CPU {100 * idle:.1f} % of a core with no client "
          f"(pamctl record beside it, a plain DDS reader of every state: {100 * reader:.1f} %), "
          f"{100 * full:.1f} % with one Foxglove client taking every PlantState ({got} in {a.duration:g} s = "
          f"{got / a.duration:.0f}/s)", flush=True)
    latency_line(rate, "every state", r)
    latency_line(rate, f"decimation {rate // 100} (100/s)", r10)


print(f"# bench_bridge: {a.rounds} rounds of {a.duration:g} s, domain {a.domain}, "
      f"load average {os.getloadavg()[0]:.2f}", flush=True)
for rate in (1000, 10000):
    for coalesce in (500, 0):
        cpu_share(rate, coalesce)
if chromium:
    wake_rounds()
else:
    print("no chromium: the wake latency rounds need the two browser clients")
