#!/usr/bin/python3
"""test_check_schema.py - `pamhil-test check` refuses a case whose server:
values pamhild would refuse, with the YAML's FILE:LINE:COLUMN and pamhild's
own message (libpamconfig), and exits 2; the same case with good values passes.

    test_check_schema.py PAMHIL_TEST
"""
import os
import subprocess
import sys
import tempfile

BASE = "duration: 5\ncontroller: {command: c}\n"
BAD = [
    ("server: {plant: {m: -5}}\n",
     ":3:21: server.plant.m: [plant] m = -5 kg: must be in [0, 10000] kg"),
    ("server:\n  safety: {watchdog_timeout_s: 100}\n",
     ":4:32: server.safety.watchdog_timeout_s: [safety] safety.watchdog_timeout_s = \"100\": "
     "must be a number in (0, 60] s"),
    ("server:\n  config: {status_hz: 1000}\n",
     ":4:23: server.config.status_hz: [server] status_hz = 1000: must be a number in [0.5, 100] Hz"),
    ("server:\n  plant: {max_contraction: 0.2}\n  initial: {x: 0.3}\n",
     ":5:16: server.initial.x: a number in [0, 0.28] m, got 0.3"),
]
GOOD = "server:\n  plant: {m: 5}\n  safety: {watchdog_timeout_s: 0.5}\n  config: {status_hz: 50}\n"


def check(exe, path):
    return subprocess.run([exe, "check", path], capture_output=True, text=True, timeout=60)


def main():
    exe = sys.argv[1]
    failed = 0
    with tempfile.TemporaryDirectory() as d:
        for i, (text, want) in enumerate(BAD):
            path = os.path.join(d, "bad%d.yaml" % i)
            with open(path, "w") as f:
                f.write(BASE + text)
            r = check(exe, path)
            lines = r.stderr.strip().splitlines()
            if r.returncode != 2 or len(lines) != 1 or not lines[0].endswith(path + want):
                print("FAIL bad%d: rc %d, stderr %r, expected '%s%s'" % (i, r.returncode, r.stderr, path, want))
                failed += 1
            else:
                print("ok   bad%d: %s" % (i, lines[0]))
        path = os.path.join(d, "good.yaml")
        with open(path, "w") as f:
            f.write(BASE + GOOD)
        r = check(exe, path)
        if r.returncode != 0:
            print("FAIL good: rc %d, stderr %r" % (r.returncode, r.stderr))
            failed += 1
        else:
            print("ok   good")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
