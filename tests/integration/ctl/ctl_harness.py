"""ctl_harness.py - shared by the pamctl / example-controller integration
tests: the programs under test (paths from the command line, given by
meson), a pamhild of the test's own (its own DDS domain, so tests may run
side by side; Cyclone pinned to loopback by CYCLONEDDS_URI from the meson
test environment), and checks that fail with one clear line.
"""
import argparse
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time

# Tests check the control path, not the watchdog: a generous timeout keeps a
# loaded 2-core machine (a late pamctl) from tripping it. The watchdog has
# its own tests (issue 4).
TEST_WATCHDOG = ["--set", "safety.watchdog_timeout_s=0.5"]


# Another build directory (or checkout) may run these same tests at the
# same time, on the same domain ids: each run takes a rig id of its own, so
# that its pamhild and clients ignore the other run's samples (rig_id is the
# key every pamhil sample carries and every party checks).
def own_rig_id():
    return random.SystemRandom().randint(1000, 65000)


def parse_args():
    ap = argparse.ArgumentParser()
    ap.add_argument("--domain", type=int, required=True)
    ap.add_argument("--mode", default="sim")
    for exe in ("pamctl", "pamhild", "pamsim", "bangbang", "pid"):
        ap.add_argument("--" + exe)
    args = ap.parse_args()
    args.rig = own_rig_id()
    print(f"domain {args.domain}, rig {args.rig}", flush=True)
    return args


def fail(msg):
    print("FAIL: " + msg, flush=True)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)
    print("ok: " + msg, flush=True)


def run(cmd, timeout=120):
    cmd = [str(c) for c in cmd]
    t0 = time.monotonic()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        fail(f"{' '.join(cmd)}: no answer within {timeout} s")
    p.elapsed = time.monotonic() - t0
    return p


def run_json(cmd, timeout=120):
    p = run(cmd, timeout)
    if p.returncode != 0:
        fail(f"{' '.join(map(str, cmd))}: exit {p.returncode}: {p.stderr.strip()}")
    lines = [l for l in p.stdout.splitlines() if l.strip()]
    if len(lines) != 1:
        fail(f"{' '.join(map(str, cmd))}: expected one JSON line, got {len(lines)}: {p.stdout!r}")
    try:
        return json.loads(lines[0]), lines[0]
    except json.JSONDecodeError as e:
        fail(f"{' '.join(map(str, cmd))}: not JSON ({e}): {lines[0]!r}")


def rel_diff(a, b):
    return abs(a - b) / max(abs(b), 1e-12)


class Server:
    """pamhild on its own domain; stopped with SIGTERM (it must exit 0)."""

    def __init__(self, args, pamhild, pamctl, mode="sim", extra=(), duration=600):
        self.domain = args.domain
        self.rig = args.rig
        self.pamctl = pamctl
        self.log = tempfile.NamedTemporaryFile(prefix="pamhild-ctl-", suffix=".log", delete=False)
        cmd = [pamhild, "--mode", mode, "--domain", str(args.domain), "--rig-id", str(args.rig),
               "--duration", str(duration)]
        cmd += TEST_WATCHDOG + list(extra)
        print("server: " + " ".join(cmd), flush=True)
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT)
        # ready once pamctl gets its ServerStatus
        p = run([pamctl, "--domain", self.domain, "--rig-id", self.rig, "--timeout", "20",
                 "status", "--json"], 60)
        if p.returncode != 0:
            self.stop(check_rc=False)
            fail(f"pamhild did not come up on domain {self.domain}: {p.stderr.strip()}; "
                 f"log: {self.log_text()}")

    def ctl(self, *words, timeout=120):
        return run([self.pamctl, "--domain", self.domain, "--rig-id", self.rig] + list(words),
                   timeout)

    def ctl_json(self, *words, timeout=120):
        return run_json([self.pamctl, "--domain", self.domain, "--rig-id", self.rig] + list(words),
                        timeout)

    def scenario(self, name, attempts=3):
        """`pamctl scenario NAME --json --verbose`, again (up to `attempts`)
        while pamctl reports PlantStates lost: they travel best effort and a
        loaded machine drops UDP; figures are compared on a complete run."""
        for attempt in range(1, attempts + 1):
            p = self.ctl("scenario", name, "--json", "--verbose", timeout=180)
            if p.returncode != 0:
                fail(f"pamctl scenario {name}: exit {p.returncode}: {p.stderr.strip()}")
            print(f"pamctl: {p.stderr.strip()}")
            if "were lost" not in p.stderr:
                return json.loads(p.stdout), p.stdout.strip()
            print(f"attempt {attempt}: states lost, the run is not complete", flush=True)
        fail(f"pamctl scenario {name}: PlantStates lost in all {attempts} runs")

    def log_text(self):
        self.log.flush()
        with open(self.log.name) as f:
            return f.read()[-2000:]

    def stop(self, check_rc=True):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                if check_rc:
                    fail("pamhild did not stop within 15 s of SIGTERM")
        rc = self.proc.returncode
        os.unlink(self.log.name)
        if check_rc and rc != 0:
            fail(f"pamhild exited {rc} after SIGTERM")
        return rc

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.stop(check_rc=exc_type is None)
        return False
