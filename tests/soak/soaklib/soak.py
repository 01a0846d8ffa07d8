"""soak.py - one soak from start to end: the processes started, the
recording and the send log read as they grow, the fault schedule run, and
the figures, report and plots at the end."""
import fcntl
import json
import os
import shutil
import tempfile
import threading
import time

from .common import log, mono_ns
from .cyclictest import Cyclictest
from .events import EventLog
from .faults import Schedule, parse_loss
from .ledger import Ledger, Segment
from .netns import Netns
from .plots import plot
from .processes import Processes, rss_kib
from .recording import Recording
from .report import report
from .summary import build_summary

F_SETPIPE_SZ = 1031


class Soak:
    def __init__(self, a):
        self.a = a
        self.lock = threading.Lock()
        self.stop_event = threading.Event()
        self.workdir = a.keep or tempfile.mkdtemp(prefix="pamhil-soak-")
        os.makedirs(self.workdir, exist_ok=True)
        self.period_ns = int(round(1e9 / a.rate))
        self.W = int(a.watchdog * 1e9)
        self.t0 = None
        self.warmup_end = None
        self.rec = Recording(self.period_ns, 1 << 62)
        self.ledger = Ledger(self.rec, self.W)
        self.events = EventLog(self.W, self.period_ns)
        self.fifo = os.path.join(self.workdir, "recording.fifo")
        self.send_log = os.path.join(self.workdir, "commands.log")
        self.procs = Processes(a, self.workdir, self.fifo, self.send_log)
        self.cyclic = Cyclictest(a, self.period_ns)
        self.rss_series = []
        self.rss_start = None
        self.rss_first = None
        self.netns = None
        self.threads = []
        self.final_stop_ns = None
        self.loss_schedule = parse_loss(a.loss) if a.loss else []
        self.loss_drops = 0

    # -- readers
    def read_recording(self):
        while not self.stop_event.is_set() or self.procs.server_alive():
            try:
                fd = os.open(self.fifo, os.O_RDONLY)
            except OSError:
                time.sleep(0.05)
                continue
            try:
                fcntl.fcntl(fd, F_SETPIPE_SZ, 1 << 20)
            except OSError:
                pass
            got_any = False
            tee = None
            with os.fdopen(fd, "r", buffering=1 << 20, errors="replace") as f:
                for line in f:
                    if not got_any and self.a.keep_recording:
                        tee = open(os.path.join(self.workdir, f"recording-{len(self.rec.incarnations)}.csv"), "w")
                    got_any = True
                    if tee:
                        tee.write(line)
                    with self.lock:
                        if line.startswith("period,"):
                            self.rec.header(line)
                        else:
                            self.rec.row(line)
            if tee:
                tee.close()
            with self.lock:
                self.rec.end_incarnation()
            if not got_any and self.stop_event.is_set():
                break

    def read_send_log(self):
        buf = ""
        with open(self.send_log, "a+") as f:
            f.seek(0)
            while True:
                chunk = f.read(1 << 16)
                if not chunk:
                    if self.stop_event.is_set() and not self.procs.controller_alive():
                        rest = f.read()
                        if not rest:
                            break
                        chunk = rest
                    else:
                        time.sleep(0.05)
                        continue
                buf += chunk
                lines = buf.split("\n")
                buf = lines.pop()
                with self.lock:
                    for line in lines:
                        if line.startswith("# start"):
                            self.ledger.new_incarnation()
                        if not line or line[0] == "#":
                            continue
                        p = line.split()
                        if len(p) == 3:
                            self.ledger.add(int(p[0]), int(p[1]), p[2])

    def read_controller(self, c):
        with open(c["log"], "w") as raw:
            for line in c["proc"].stdout:
                raw.write(line)
                try:
                    ev = json.loads(line)
                except ValueError:
                    continue
                with self.lock:
                    self.events.on_controller_event(c, ev, self.procs.current_server())

    def start_thread(self, target, *args):
        t = threading.Thread(target=target, args=args, daemon=True)
        t.start()
        self.threads.append(t)

    def start_controller(self):
        c = self.procs.start_controller()
        self.start_thread(self.read_controller, c)
        return c

    # -- schedule
    def new_segment(self, name, t=None):
        t = mono_ns() if t is None else t
        with self.lock:
            if self.ledger.segments:
                self.ledger.segments[-1].t1 = t
            self.ledger.segments.append(Segment(name, t))

    def sample_rss(self):
        srv = self.procs.current_server()
        if srv is None or srv["proc"].poll() is not None:
            return None
        r = rss_kib(srv["pid"])
        if r is not None:
            self.rss_series.append(((mono_ns() - self.t0) / 1e9, r, srv["index"]))
        return r

    def run(self):
        self.start()
        a = self.a
        end = self.t0 + int(a.duration * 1e9)
        next_report = self.t0 + int(a.report_every * 1e9)
        next_rss = self.t0
        schedule = Schedule(self)
        warm_done = False
        while True:
            now = mono_ns()
            if now >= end:
                break
            if not warm_done and now >= self.warmup_end:
                warm_done = True
                self.rss_start = self.sample_rss()
                if a.cyclictest == "alongside":
                    self.cyclic.start_alongside()
            if now >= next_rss:
                self.sample_rss()
                next_rss += 5_000_000_000
            schedule.tick(now)
            if now >= next_report:
                report(self, final=False)
                next_report += int(a.report_every * 1e9)
            srv = self.procs.servers[-1]
            if srv["proc"].poll() is not None:
                raise RuntimeError(f"pamhild exited ({srv['proc'].returncode}); log {srv['log']}")
            with self.lock:
                self.ledger.classify()
            time.sleep(0.05)
        self.finish()

    def start(self):
        """namespaces, stress, readers, the first server and controller; sets t0"""
        a = self.a
        os.mkfifo(self.fifo)
        open(self.send_log, "w").close()
        if a.netns:
            self.netns = Netns(self.workdir)
            self.procs.netns = self.netns
            self.netns.create()
            log(f"network namespaces {self.netns.srv} ({self.netns.ip_srv}, {self.netns.if_srv}) and "
                f"{self.netns.ctl} ({self.netns.ip_ctl}, {self.netns.if_ctl}); loss by nftables in {self.netns.ctl}")
        self.procs.start_stress()
        if a.cyclictest == "before":
            self.cyclic.run_before()
        for target in (self.read_recording, self.read_send_log):
            self.start_thread(target)
        srv = self.procs.start_server()
        self.rss_first = srv.get("rss_first")
        log(f"pamhild pid {srv['pid']}: RT thread on cpu {a.rt_cpu} (SCHED_FIFO {a.priority}), DDS on cpu "
            f"{a.ctl_cpu}; {a.rate:g} Hz; workdir {self.workdir}")
        self.t0 = mono_ns()
        self.warmup_end = self.t0 + int(a.warmup * 1e9)
        self.rec.warmup_end_ns = self.warmup_end
        self.new_segment("loss 0%" if self.loss_schedule else "soak", self.t0)
        self.start_controller()
        log(f"controller on cpu {a.ctl_cpu}{' SCHED_FIFO %d' % a.ctl_priority if a.ctl_priority else ''}; "
            f"faults {a.faults}; running {a.duration:g} s")

    def finish(self):
        a = self.a
        self.rss_end = self.sample_rss()  # the soak's end, before anything is torn down
        self.final_stop_ns = mono_ns()
        for c in self.procs.controllers:
            self.procs.stop_controller(c)
        time.sleep(max(0.3, 3 * a.watchdog))  # the last commands' window W, recorded
        self.cyclic.stop_alongside()
        self.rss_after_stop = self.sample_rss()
        self.procs.stop_server(self.procs.servers[-1])
        self.stop_event.set()
        # unblock a reader waiting for a writer that never comes
        try:
            fd = os.open(self.fifo, os.O_WRONLY | os.O_NONBLOCK)
            os.close(fd)
        except OSError:
            pass
        for t in self.threads:
            t.join(timeout=30)
        self.procs.stop_stress()
        if self.netns:
            self.loss_drops = self.netns.drops_total + self.netns.dropped()
        with self.lock:
            self.ledger.segments[-1].t1 = self.final_stop_ns
            self.ledger.classify(final=True)
        self.summary = build_summary(self)
        report(self, final=True)
        if a.json:
            with open(a.json, "w") as f:
                json.dump(self.summary, f, indent=1)
            log(f"JSON summary: {a.json}")
        if a.plot:
            plot(self, a.plot)

    def cleanup(self):
        for c in self.procs.controllers:
            if c["proc"].poll() is None:
                c["proc"].kill()
        for s in self.procs.servers:
            if s["proc"].poll() is None:
                s["proc"].kill()
        self.cyclic.kill()
        self.procs.stop_stress()
        if self.netns:
            self.netns.delete()
        try:
            os.unlink(self.fifo)
        except OSError:
            pass
        if not self.a.keep:
            shutil.rmtree(self.workdir, ignore_errors=True)
