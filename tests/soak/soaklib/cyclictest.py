"""cyclictest.py - the baseline: cyclictest on pamhild's RT core, before the
soak at pamhild's priority or alongside it one priority below."""
import math
import re
import shutil
import signal
import subprocess

from .common import log
from .hist import Hist


class Cyclictest:
    def __init__(self, a, period_ns):
        self.a = a
        self.period_ns = period_ns
        self.result = None  # the summary of the JSON's "cyclictest"
        self.hist = None
        self.proc = None
        self.prio = None

    def cmd(self, prio, seconds=None):
        cmd = ["cyclictest", "-m", "-q", "-p", str(prio), "-a", str(self.a.rt_cpu), "-t", "1",
               "-i", str(int(round(self.period_ns / 1000))), "-h", "5000"]
        if seconds:
            cmd += ["-D", f"{int(math.ceil(seconds))}"]
        return cmd

    def parse(self, out, mode, prio):
        h = Hist()
        for line in out.splitlines():
            m = re.match(r"^(\d{6}) (\d+)", line)
            if m and int(m.group(2)):
                h.b[int(m.group(1))] += int(m.group(2))
                h.n += int(m.group(2))
        mx = re.search(r"# Max Latencies: (\d+)", out)
        mn = re.search(r"# Min Latencies: (\d+)", out)
        ov = re.search(r"# Histogram Overflows: (\d+)", out)
        h.over = int(ov.group(1)) if ov else 0
        h.n += h.over
        h.max = float(mx.group(1)) if mx else None
        h.min = float(mn.group(1)) if mn else None
        h.sum = sum(k * v for k, v in h.b.items())
        d = h.summary()
        d.pop("over_100ms", None)
        d["over_5ms"] = h.over  # cyclictest's histogram overflows (-h 5000)
        d.update({"mode": mode, "priority": prio, "cpu": self.a.rt_cpu,
                  "interval_us": int(round(self.period_ns / 1000)),
                  "over_period": sum(v for k, v in h.b.items() if k >= self.period_ns / 1000) + h.over})
        self.hist = h
        return d

    def run_before(self):
        if shutil.which("cyclictest") is None:
            raise RuntimeError("--cyclictest needs cyclictest (apt-get install rt-tests)")
        s = self.a.cyclictest_s
        log(f"cyclictest before the soak: {' '.join(self.cmd(self.a.priority, s))}")
        r = subprocess.run(self.cmd(self.a.priority, s), capture_output=True, text=True)
        self.result = self.parse(r.stdout, "before", self.a.priority)

    def start_alongside(self):
        if shutil.which("cyclictest") is None:
            raise RuntimeError("--cyclictest needs cyclictest (apt-get install rt-tests)")
        prio = max(1, self.a.priority - 1)
        self.prio = prio
        self.proc = subprocess.Popen(self.cmd(prio), stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, text=True)

    def stop_alongside(self):
        p = self.proc
        if p is None:
            return
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=30)
        self.result = self.parse(out, "alongside", self.prio)
        self.proc = None

    def kill(self):
        if self.proc and self.proc.poll() is None:
            self.proc.kill()
