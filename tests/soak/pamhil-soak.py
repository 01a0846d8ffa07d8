#!/usr/bin/env python3
"""pamhil-soak - run pamhild and a controller side by side for a long time, on
two cores, inject faults on a schedule, and report what a user must be able to
trust at the end: timing, commands, states, safety trips, memory.

  pamhil-soak [--duration S] [--stress N] [--json FILE] [--plot DIR] [--rate HZ]
              [--faults separation,bias,pause|none] [--fault-every S]
              [--cyclictest alongside|before|none] [--report-every S] ...
  pamhil-soak --help     every option; docs/realtime.md explains every figure

pamhild runs its RT thread on --rt-cpu (SCHED_FIFO --priority) and its DDS
threads on --ctl-cpu; the controller (pamhil-soak-controller) is pinned to
--ctl-cpu too. The server records every period into a FIFO that this script
reads as it goes (so a 4 h soak needs no disk); the controller logs every
command it writes (seq, send time). From those two streams:

  applied      a command whose seq appears in the recording's last_valve_seq
  superseded   not applied, but a newer command was applied within W of its
               sending (ValveCommand is KEEP_LAST 1: the newest wins)
  blocked      not applied, nothing newer applied within W, and the safety
               layer was tripped in that window (commands blocked)
  unobserved   not applied and no recorded server period covers [sent, sent+W]
               (server down or starting, or its recording lost to a SIGKILL)
  late         not applied, not tripped, and the first newer command reached
               the plant only after W: the command path stalled for > W
  lost         every other command: a server ran and took commands, yet
               neither this command nor any newer one reached the plant in
               W + 2 s (e.g. a controller's last command that never arrived)
  reordered    periods in which the applied seq is smaller than a seq applied
               before (over the whole soak, across restarts: seqs start at
               each controller's CLOCK_MONOTONIC ns, so they keep increasing)
  applied_twice  the subset of reordered where that seq had been applied before
W is the watchdog timeout (--watchdog, the server's safety.watchdog_timeout_s).

Trips come from the recording (safety_state 0 -> 1) and are expected when a
window opened for their cause contains them: the controller's own (before a
separation or a pause), a controller kill, a loss segment marked '!'.
Exit: 0 done (the figures may still be bad: read them), 1 failure to run,
2 bad usage, 77 cannot run here (--netns without root or ip netns).
"""
import argparse
import bisect
import collections
import fcntl
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

# filled in by meson (configure_file); unused when the file is run unconfigured
LOOPBACK_XML_SOURCE = "@LOOPBACK_XML_SOURCE@"
PAMHIL_DATADIR = "@PAMHIL_DATADIR@"
BUILD_ROOT = "@BUILD_ROOT@"

EXIT_OK, EXIT_FAIL, EXIT_USAGE, EXIT_SKIP = 0, 1, 2, 77
F_SETPIPE_SZ = 1031
CAUSES = ["none", "overspeed", "load_separation", "watchdog", "pressure_limit", "stroke_limit",
          "position_limit", "can_heartbeat", "can_bus_off", "can_error_passive", "can_stale_pdo", "residual"]
OVERRUN_BORDER_NS = 50_000  # periods ending within 50 us of the next wake: either way
REJECTS = ["not_finite", "mode_range", "u_range", "force_range", "unknown_rig", "stale", "out_of_order",
           "blocked", "fault_range", "mailbox_full", "lockstep", "can_frame"]
CLASSIFY_MARGIN_NS = 2_000_000_000  # classify a command once the recording is this far past sent + W
SUMMARY_RE = re.compile(
    r"(\d+) periods, (\d+) overruns \((\d+) periods skipped\), wake latency p50 ([\d.]+) p99 ([\d.]+) "
    r"max ([\d.]+) us, compute p50 ([\d.]+) p99 ([\d.]+) max ([\d.]+) us, (\d+) commands applied, "
    r"(\d+) superseded, (\d+) rejected, (\d+) safety trips, (\d+) states dropped")


def mono_ns():
    return time.clock_gettime_ns(time.CLOCK_MONOTONIC)


def log(msg):
    print(msg, flush=True)


# ---------------------------------------------------------------- histograms

class Hist:
    """Latencies in whole microseconds (exact counts up to 100 ms, then one
    overflow bucket with its max)."""
    LIMIT_US = 100_000

    def __init__(self):
        self.b = collections.Counter()
        self.n = 0
        self.over = 0
        self.max = None
        self.min = None
        self.sum = 0.0

    def add(self, us):
        self.n += 1
        self.sum += us
        self.max = us if self.max is None or us > self.max else self.max
        self.min = us if self.min is None or us < self.min else self.min
        if us >= self.LIMIT_US:
            self.over += 1
        else:
            self.b[int(us)] += 1

    def pct(self, q):
        if self.n == 0:
            return None
        want = q * self.n
        seen = 0
        for us in sorted(self.b):
            seen += self.b[us]
            if seen >= want:
                return float(us) + 0.5  # bucket middle
        return self.max

    def shifted(self, d_us):
        h = Hist()
        for us, c in self.b.items():
            h.b[max(0, us + d_us)] += c
        h.n, h.over, h.sum = self.n, self.over, self.sum + d_us * self.n
        h.max = None if self.max is None else self.max + d_us
        h.min = None if self.min is None else self.min + d_us
        return h

    def summary(self):
        if self.n == 0:
            return {"samples": 0}
        return {"samples": self.n, "min": round(self.min, 1), "mean": round(self.sum / self.n, 2),
                "p50": self.pct(0.5), "p99": self.pct(0.99), "p999": self.pct(0.999),
                "max": round(self.max, 1), "over_100ms": self.over}


# ---------------------------------------------------------------- the server's recording

class Recording:
    """Every period of every pamhild incarnation, as read from the FIFO:
    applied command transitions, trips, coverage, period-end latency."""

    def __init__(self, period_ns, warmup_end_ns):
        self.period_ns = period_ns
        self.warmup_end_ns = warmup_end_ns
        self.incarnations = []
        self.cur = None
        self.col = {}
        self.tr_t, self.tr_seq = [], []  # applied transitions, time-ordered
        self.applied_first = {}           # seq -> t of its first period
        self.max_applied = 0
        self.recent = collections.deque()
        self.recent_set = set()
        self.reorder_events = []          # (t, seq, max before)
        self.duplicates = 0
        self.late_applied = 0
        self.classified_upto_seq = 0
        self.trips = []                   # dicts t, cause, server
        self.tripped = []                 # [t_start, t_end]
        self.stalls = []                  # (t, gap) of recorded periods > 5 ms apart
        self.horizon_ns = 0
        self.rows = 0
        self.bad_rows = 0

    def header(self, line):
        if self.cur is not None:  # the next server opened the FIFO before we saw the last one's EOF
            self.end_incarnation()
        cols = line.strip().split(",")
        self.col = {c: i for i, c in enumerate(cols)}
        self.cur = {"index": len(self.incarnations), "rows": 0, "first_t": None, "last_t": None,
                    "last_seq": 0, "state": 0, "transitions": 0, "trips": 0, "grid_t0": None,
                    "end_lat": Hist(), "end_lat_all": Hist(), "derived_overruns": 0,
                    "derived_borderline": 0, "derived_missed": 0, "first_period": None, "last_period": None}
        self.incarnations.append(self.cur)

    def row(self, line):
        c = self.cur
        if c is None:
            return
        f = line.split(",")
        if len(f) != len(self.col) or not line.endswith("\n"):
            self.bad_rows += 1  # a SIGKILLed server's last row, cut in the middle
            return
        try:
            period = int(f[self.col["period"]])
            t = int(f[self.col["t_mono_ns"]])
            seq = int(f[self.col["last_valve_seq"]])
            state = int(f[self.col["safety_state"]])
            cause = int(f[self.col["safety_cause"]])
        except (ValueError, IndexError, KeyError):
            self.bad_rows += 1
            return
        self.rows += 1
        P = self.period_ns
        if c["rows"] == 0:
            c["first_t"] = t
            c["first_applied_t"] = None
            c["first_period"] = period
            c["grid_t0"] = t - 2_000  # its planned wake at the latest; moved earlier below, anchored at the end
        else:
            # rt_loop.c (skip policy): the next wake is the first grid point after
            # the previous period's end, so each latency needs only that end
            # and the grid's phase (no drift after a misjudged overrun)
            g = c["grid_t0"]
            prev = c["last_t"]
            planned = g + P * ((prev - g) // P + 1)
            lat = t - planned
            if lat < 2_000:  # no period ends 2 us after its planned wake: the phase was late
                c["grid_t0"] -= 2_000 - lat
                planned -= 2_000 - lat
                lat = 2_000
            us = lat / 1000.0
            c["end_lat_all"].add(us)
            if t >= self.warmup_end_ns:
                c["end_lat"].add(us)
            # the grid's phase is known to a few us only, and the row's time is
            # taken a little before the period really ends: a period this close
            # to the next wake may be judged either way (counted, to bound the diff)
            if abs(t - planned - P) < OVERRUN_BORDER_NS:
                c["derived_borderline"] += 1
            if t > planned + P:
                c["derived_overruns"] += 1
                c["derived_missed"] += (t - planned - P) // P + 1
            gap = t - prev
            if gap > 5_000_000:
                self.stalls.append((t, gap))
        c["rows"] += 1
        c["last_t"] = t
        c["last_period"] = period
        self.horizon_ns = t
        if seq != c["last_seq"] and seq != 0:
            c["transitions"] += 1
            if c["first_applied_t"] is None:
                c["first_applied_t"] = t
            if seq <= self.max_applied:
                self.reorder_events.append((t, seq, self.max_applied))
                if seq in self.recent_set:
                    self.duplicates += 1
            else:
                self.max_applied = seq
            if seq < self.classified_upto_seq and seq not in self.applied_first:
                self.late_applied += 1
            self.tr_t.append(t)
            self.tr_seq.append(seq)
            self.applied_first.setdefault(seq, t)
            self.recent.append(seq)
            self.recent_set.add(seq)
            if len(self.recent) > 200_000:
                self.recent_set.discard(self.recent.popleft())
        c["last_seq"] = seq
        if state == 1 and c["state"] == 0:
            # the RT thread itself stalled just before? (the whole machine did)
            stall = max((g for (ts, g) in self.stalls if t - 300_000_000 <= ts <= t), default=0)
            self.trips.append({"t_ns": t, "cause": CAUSES[cause] if 0 <= cause < len(CAUSES) else str(cause),
                               "server": c["index"], "period": period,
                               "server_stall_ms": round(stall / 1e6, 1)})
            self.tripped.append([t, None])
            c["trips"] += 1
        elif state == 0 and c["state"] == 1 and self.tripped and self.tripped[-1][1] is None:
            self.tripped[-1][1] = t
            if self.trips and self.trips[-1]["server"] == c["index"]:
                self.trips[-1]["cleared_t_ns"] = t
        c["state"] = state

    def end_incarnation(self):
        if self.tripped and self.tripped[-1][1] is None and self.cur is not None:
            self.tripped[-1][1] = self.cur["last_t"]
        self.cur = None

    # queries for the command ledger
    def covered(self, t0, t1):
        for c in self.incarnations:
            if c["first_t"] is not None and c["first_t"] <= t0 and c["last_t"] >= t1:
                return True
        return False

    def tripped_within(self, t0, t1):
        for a, b in reversed(self.tripped):
            if (b is None or b >= t0) and a <= t1:
                return True
            if b is not None and b < t0 and a < t0 - 600_000_000_000:
                break
        return False

    def newer_applied_within(self, seq, t0, t1):
        i = bisect.bisect_left(self.tr_t, t0)
        while i < len(self.tr_t) and self.tr_t[i] <= t1:
            if self.tr_seq[i] > seq:
                return True
            i += 1
        return False

    def prune(self, before_t, below_seq):
        """drop what no pending command can ask about any more"""
        self.classified_upto_seq = max(self.classified_upto_seq, below_seq)
        k = bisect.bisect_left(self.tr_t, before_t)
        if k > 50_000:
            for s in self.tr_seq[:k]:
                self.applied_first.pop(s, None)
            del self.tr_t[:k]
            del self.tr_seq[:k]


class Segment:
    """Counts of one stretch of the soak (a loss level, a controller or server incarnation)."""
    CLASSES = ("applied", "superseded", "blocked", "unobserved", "late", "lost", "stale_rejected",
               "stale_applied")

    def __init__(self, name, t_ns):
        self.name = name
        self.t0 = t_ns
        self.t1 = None
        self.n = collections.Counter()
        self.lat = Hist()
        self.reordered = 0
        self.trips = []

    def to_json(self, t_origin):
        d = {"name": self.name, "from_s": round((self.t0 - t_origin) / 1e9, 3),
             "to_s": None if self.t1 is None else round((self.t1 - t_origin) / 1e9, 3),
             "commands_sent": sum(self.n.values()), "commands_reordered": self.reordered,
             "apply_latency_us": {k: self.lat.summary().get(k) for k in ("p50", "p99", "max")},
             "trips": self.trips}
        for k in self.CLASSES:
            d["commands_" + k] = self.n[k]
        return d


class Ledger:
    """Every command sent, classified against the recording (see the top)."""

    def __init__(self, rec, window_ns):
        self.rec = rec
        self.W = window_ns
        self.pending = collections.deque()
        self.n = collections.Counter()
        self.lat = Hist()
        self.sent = 0
        self.stale_sent = 0
        self.lost_examples = []
        self.segments = []
        self.prev_send = None
        self.ctl_gaps = []  # (from, to): the controller wrote nothing for > 20 ms

    def new_incarnation(self):
        self.prev_send = None

    def add(self, seq, t, flag):
        if self.prev_send is not None and t - self.prev_send > 20_000_000:
            self.ctl_gaps.append((self.prev_send, t))
        self.prev_send = t
        self.pending.append((seq, t, flag))
        self.sent += 1
        if flag == "s":
            self.stale_sent += 1

    def segment_at(self, t):
        for s in reversed(self.segments):
            if s.t0 <= t:
                return s
        return self.segments[0] if self.segments else None

    def classify(self, final=False):
        rec = self.rec
        last_seq = 0
        while self.pending:
            seq, t, flag = self.pending[0]
            if not final and t + self.W + CLASSIFY_MARGIN_NS > rec.horizon_ns:
                break
            self.pending.popleft()
            last_seq = seq
            a = rec.applied_first.get(seq)
            if a is not None:
                k = "stale_applied" if flag == "s" else "applied"
                self.lat.add((a - t) / 1000.0)
            elif flag == "s":
                k = "stale_rejected"
            elif rec.newer_applied_within(seq, t, t + self.W):
                k = "superseded"
            elif not rec.covered(t, t + self.W):
                k = "unobserved"
            elif rec.tripped_within(t, t + self.W):
                k = "blocked"
            elif rec.newer_applied_within(seq, t + self.W, t + self.W + CLASSIFY_MARGIN_NS):
                k = "late"
            else:
                k = "lost"
                if len(self.lost_examples) < 20:
                    self.lost_examples.append({"seq": seq, "t_ns": t})
            self.n[k] += 1
            seg = self.segment_at(t)
            if seg is not None:
                seg.n[k] += 1
                if a is not None:
                    seg.lat.add((a - t) / 1000.0)
        if last_seq:
            oldest = self.pending[0][1] if self.pending else rec.horizon_ns
            rec.prune(oldest - self.W - 1_000_000_000, last_seq)


# ---------------------------------------------------------------- processes and places

def find_program(name, args_path):
    if args_path:
        return args_path
    here = os.path.dirname(os.path.abspath(__file__))
    roots = [here]
    env_build = os.environ.get("PAMHIL_BUILD_ROOT")
    for b in (env_build, BUILD_ROOT):
        if b and not b.startswith("@"):
            roots += [os.path.join(b, "server", "pamhild"), os.path.join(b, "server", "pamctl"),
                      os.path.join(b, "tests", "soak")]
    for r in roots:
        p = os.path.join(r, name)
        if os.path.isfile(p) and os.access(p, os.X_OK):
            return p
    return shutil.which(name)


def loopback_xml():
    here = os.path.dirname(os.path.abspath(__file__))
    cands = [os.path.join(here, "..", "share", "pamhil", "cyclonedds-loopback.xml")]
    if not PAMHIL_DATADIR.startswith("@"):
        cands.append(os.path.join(PAMHIL_DATADIR, "cyclonedds-loopback.xml"))
    if not LOOPBACK_XML_SOURCE.startswith("@"):
        cands.append(LOOPBACK_XML_SOURCE)
    src = os.environ.get("PAMHIL_SOURCE_ROOT")
    if src:
        cands.append(os.path.join(src, "tests", "cyclonedds-loopback.xml"))
    for c in cands:
        if os.path.isfile(c):
            return os.path.abspath(c)
    return None


def rss_kib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def run_quiet(cmd, check=True):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {r.stderr.strip() or r.returncode}")
    return r


class Netns:
    """Two network namespaces (server, controller) joined by a veth pair, each
    with a Cyclone config pinned to its end (no multicast, peers = both
    addresses), and packet loss by nftables inside the controller's."""

    def __init__(self, workdir):
        tag = os.getpid()
        self.srv, self.ctl = f"pamhil-srv-{tag}", f"pamhil-ctl-{tag}"
        self.if_srv, self.if_ctl = f"pshv{tag % 100000}", f"pchv{tag % 100000}"
        sub = 16 + tag % 200
        self.ip_srv, self.ip_ctl = f"10.213.{sub}.1", f"10.213.{sub}.2"
        self.xml_srv = os.path.join(workdir, "cyclonedds-srv.xml")
        self.xml_ctl = os.path.join(workdir, "cyclonedds-ctl.xml")
        self.up = False
        self.loss = 0
        self.drops_total = 0

    @staticmethod
    def available():
        if os.geteuid() != 0:
            return "not root: network namespaces need CAP_SYS_ADMIN"
        if shutil.which("ip") is None or shutil.which("nft") is None:
            return "ip (iproute2) or nft (nftables) not installed"
        r = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True)
        if r.returncode != 0:
            return "ip netns unavailable: " + r.stderr.strip()
        probe = f"pamhil-probe-{os.getpid()}"  # listing may work where creating does not (a container)
        r = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True)
        if r.returncode != 0:
            return "cannot create a network namespace: " + r.stderr.strip()
        # entering it remounts / as a slave, which fails where / is not a
        # mount point (a chroot): then nothing can run inside a namespace
        r = subprocess.run(["ip", "-n", probe, "link", "set", "lo", "up"], capture_output=True, text=True)
        subprocess.run(["ip", "netns", "del", probe], capture_output=True)
        if r.returncode != 0:
            return "cannot enter a network namespace (ip -n): " + r.stderr.strip()
        return None

    @staticmethod
    def remove_stale():
        """namespaces of earlier runs whose pamhil-soak died without cleaning up"""
        r = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True)
        for line in r.stdout.splitlines():
            m = re.match(r"(pamhil-(?:srv|ctl)-(\d+))", line)
            if m and not os.path.exists(f"/proc/{m.group(2)}"):
                subprocess.run(["ip", "netns", "del", m.group(1)], capture_output=True)

    def xml(self, iface, peers):
        p = "".join(f'<Peer address="{a}"/>' for a in peers)
        return ('<?xml version="1.0" encoding="UTF-8" ?>\n'
                '<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any">\n'
                f'  <General><Interfaces><NetworkInterface name="{iface}"/></Interfaces>\n'
                '    <AllowMulticast>false</AllowMulticast></General>\n'
                '  <Discovery><ParticipantIndex>auto</ParticipantIndex>'
                '<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>\n'
                f'    <Peers>{p}</Peers></Discovery>\n'
                '</Domain></CycloneDDS>\n')

    def create(self):
        self.remove_stale()
        steps = [["ip", "netns", "add", self.srv], ["ip", "netns", "add", self.ctl]]
        self.up = True  # from here on, delete() cleans up whatever exists
        for s in steps:
            run_quiet(s)
        for s in (["ip", "link", "add", self.if_srv, "netns", self.srv, "type", "veth", "peer", "name",
                   self.if_ctl, "netns", self.ctl],
                  ["ip", "-n", self.srv, "addr", "add", self.ip_srv + "/24", "dev", self.if_srv],
                  ["ip", "-n", self.ctl, "addr", "add", self.ip_ctl + "/24", "dev", self.if_ctl],
                  ["ip", "-n", self.srv, "link", "set", self.if_srv, "up"],
                  ["ip", "-n", self.ctl, "link", "set", self.if_ctl, "up"],
                  ["ip", "-n", self.srv, "link", "set", "lo", "up"],
                  ["ip", "-n", self.ctl, "link", "set", "lo", "up"]):
            run_quiet(s)
        peers = [self.ip_srv, self.ip_ctl]
        with open(self.xml_srv, "w") as f:
            f.write(self.xml(self.if_srv, peers))
        with open(self.xml_ctl, "w") as f:
            f.write(self.xml(self.if_ctl, peers))
        self.set_loss(0)

    def set_loss(self, pct):
        """drop pct % of the UDP packets in and out of the controller's namespace"""
        rules = ""
        if pct > 0:
            match = "meta l4proto udp" + (f" numgen random mod 100 < {pct}" if pct < 100 else "")
            rules = (f"  chain in {{ type filter hook input priority 0; policy accept;\n"
                     f"    {match} counter drop; }}\n"
                     f"  chain out {{ type filter hook output priority 0; policy accept;\n"
                     f"    {match} counter drop; }}\n")
        self.drops_total += self.dropped()
        script = ("table inet pamhil_loss\ndelete table inet pamhil_loss\n"
                  f"table inet pamhil_loss {{\n{rules}}}\n")
        r = subprocess.run(["ip", "netns", "exec", self.ctl, "nft", "-f", "-"], input=script,
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError("nft: " + r.stderr.strip())
        self.loss = pct

    def dropped(self):
        r = subprocess.run(["ip", "netns", "exec", self.ctl, "nft", "list", "table", "inet", "pamhil_loss"],
                           capture_output=True, text=True)
        return sum(int(x) for x in re.findall(r"counter packets (\d+)", r.stdout))

    def delete(self):
        if not self.up:
            return
        for ns in (self.ctl, self.srv):  # the veth pair goes with them
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)
        self.up = False


# ---------------------------------------------------------------- the soak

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
        self.expect = []     # [cause, from, until, must, source, used]
        self.servers = []    # dicts: proc, pid, start, stop, log, last_status, final_status, summary
        self.controllers = []  # dicts: proc, start, killed, end, progress
        self.status_hist = []  # (t, server, rejected[], commands_applied) of every ServerStatus seen
        self.rss_series = []
        self.rss_start = None
        self.rss_first = None
        self.cyclic = None
        self.cyclic_proc = None
        self.stress_proc = None
        self.netns = None
        self.threads = []
        self.final_stop_ns = None
        self.fifo = os.path.join(self.workdir, "recording.fifo")
        self.send_log = os.path.join(self.workdir, "commands.log")
        self.loss_schedule = parse_loss(a.loss) if a.loss else []
        self.loss_drops = 0

    # -- environment for each side
    def env_for(self, side):
        e = dict(os.environ)
        if self.netns:
            e["CYCLONEDDS_URI"] = "file://" + (self.netns.xml_srv if side == "srv" else self.netns.xml_ctl)
        return e

    def prefix_for(self, side):
        if not self.netns:
            return []
        return ["ip", "netns", "exec", self.netns.srv if side == "srv" else self.netns.ctl]

    # -- readers
    def read_recording(self):
        while not self.stop_event.is_set() or self.server_alive():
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

    def server_alive(self):
        return any(s["proc"].poll() is None for s in self.servers)

    def read_send_log(self):
        buf = ""
        with open(self.send_log, "a+") as f:
            f.seek(0)
            while True:
                chunk = f.read(1 << 16)
                if not chunk:
                    if self.stop_event.is_set() and not self.controller_alive():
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

    def controller_alive(self):
        return any(c["proc"].poll() is None for c in self.controllers)

    def read_controller(self, c):
        with open(c["log"], "w") as raw:
            for line in c["proc"].stdout:
                raw.write(line)
                try:
                    ev = json.loads(line)
                except ValueError:
                    continue
                with self.lock:
                    self.on_controller_event(c, ev)

    def on_controller_event(self, c, ev):
        kind = ev.get("ev")
        if kind == "status":
            srv = self.current_server()
            if srv is not None:
                srv["last_status"] = ev
                self.status_hist.append((ev["t_ns"], srv["index"], ev["rejected"], ev["commands_applied"]))
        elif kind == "expect":
            self.expect.append([ev["cause"], ev["t_ns"], ev["until_ns"], True, "controller", False])
        elif kind == "end":
            c["end"] = ev
        elif kind == "progress":
            c["progress"] = ev
        elif kind in ("trip", "fault", "server_cmd", "recovered", "server_restart", "reset_gave_up", "start"):
            c["events"].append(ev)

    def current_server(self):
        return self.servers[-1] if self.servers else None

    # -- processes
    def start_server(self):
        a = self.a
        n = len(self.servers)
        cmd = self.prefix_for("srv") + [
            a.pamhild, "--domain", str(a.domain), "--rig-id", str(a.rig_id), "--rate", f"{a.rate:g}",
            "--cpu", str(a.rt_cpu), "--priority", str(a.priority), "--set", f"rt.comms_cpu={a.ctl_cpu}",
            "--record", self.fifo, "--set", f"safety.watchdog_timeout_s={a.watchdog:g}"]
        if a.max_age_ms:
            cmd += ["--set", f"server.command_max_age_ms={a.max_age_ms:g}"]
        for extra in a.server_set:
            cmd += ["--set", extra]
        logpath = os.path.join(self.workdir, f"pamhild-{n}.log")
        lf = open(logpath, "w")
        proc = subprocess.Popen(cmd, stdout=lf, stderr=subprocess.STDOUT, env=self.env_for("srv"))
        srv = {"index": n, "proc": proc, "pid": proc.pid, "log": logpath, "start_ns": mono_ns(),
               "stop_ns": None, "last_status": None, "final_status": None, "summary": None,
               "stopped_by": None, "cmd": cmd}
        self.servers.append(srv)
        t_give_up = time.monotonic() + 30
        while time.monotonic() < t_give_up:
            with open(logpath, errors="replace") as f:
                text = f.read()
            if "serving rig" in text:
                srv["rss_first"] = rss_kib(proc.pid)
                return srv
            if proc.poll() is not None:
                break
            time.sleep(0.05)
        raise RuntimeError(f"pamhild did not start (log {logpath}):\n{text}")

    def stop_server(self, srv, sig=signal.SIGTERM, query_status=True):
        if query_status and srv["proc"].poll() is None:
            st = self.pamctl_status()
            if st is not None:
                srv["final_status"] = st
        srv["rss_end"] = rss_kib(srv["pid"])
        srv["stopped_by"] = signal.Signals(sig).name
        if srv["proc"].poll() is None:
            srv["proc"].send_signal(sig)
        try:
            srv["proc"].wait(30)
        except subprocess.TimeoutExpired:
            srv["proc"].kill()
            srv["proc"].wait()
        srv["stop_ns"] = mono_ns()
        with open(srv["log"], errors="replace") as f:
            m = SUMMARY_RE.search(f.read())
        if m:
            v = [float(x) for x in m.groups()]
            srv["summary"] = {"periods": int(v[0]), "overruns": int(v[1]), "missed_periods": int(v[2]),
                              "wake_p50": v[3], "wake_p99": v[4], "wake_max": v[5], "compute_p50": v[6],
                              "compute_p99": v[7], "compute_max": v[8], "commands_applied": int(v[9]),
                              "commands_superseded": int(v[10]), "rejected": int(v[11]),
                              "safety_trips": int(v[12]), "states_dropped": int(v[13])}

    def pamctl_status(self):
        if not self.a.pamctl:
            return None
        cmd = self.prefix_for("srv") + [self.a.pamctl, "--domain", str(self.a.domain), "--rig-id",
                                        str(self.a.rig_id), "--timeout", "5", "status", "--json"]
        r = subprocess.run(cmd, capture_output=True, text=True, env=self.env_for("srv"))
        try:
            return json.loads(r.stdout) if r.returncode == 0 else None
        except ValueError:
            return None

    def start_controller(self):
        a = self.a
        n = len(self.controllers)
        cmd = self.prefix_for("ctl") + [
            a.controller, "--domain", str(a.domain), "--rig-id", str(a.rig_id), "--duration", "1e7",
            "--cpu", str(a.ctl_cpu), "--priority", str(a.ctl_priority), "--faults", a.faults,
            "--fault-every", f"{a.fault_every:g}", "--pause", f"{a.pause:g}", "--watchdog", f"{a.watchdog:g}",
            "--setpoint-hold", f"{a.setpoint_hold:g}", "--seed", str(a.seed + n), "--send-log", self.send_log]
        if a.no_lift_lower:
            cmd.append("--no-lift-lower")
        if a.stale_every:
            cmd += ["--stale-every", str(a.stale_every)]
        errlog = open(os.path.join(self.workdir, f"controller-{n}.err"), "w")
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=errlog, text=True, env=self.env_for("ctl"))
        c = {"index": n, "proc": proc, "start_ns": mono_ns(), "killed_ns": None, "end": None, "events": [],
             "progress": None,
             "log": os.path.join(self.workdir, f"controller-{n}.jsonl")}
        self.controllers.append(c)
        t = threading.Thread(target=self.read_controller, args=(c,), daemon=True)
        t.start()
        self.threads.append(t)
        return c

    def stop_controller(self, c, sig=signal.SIGTERM):
        if c["proc"].poll() is None:
            c["proc"].send_signal(sig)
        try:
            c["proc"].wait(15)
        except subprocess.TimeoutExpired:
            c["proc"].kill()
            c["proc"].wait()
        if sig == signal.SIGKILL:
            c["killed_ns"] = mono_ns()

    def start_stress(self):
        if not self.a.stress:
            return
        if shutil.which("stress-ng") is None:
            raise RuntimeError("--stress needs stress-ng (apt-get install stress-ng)")
        self.stress_proc = subprocess.Popen(["stress-ng", "--cpu", str(self.a.stress), "--timeout", "0"],
                                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                            start_new_session=True)

    def stop_stress(self):
        if self.stress_proc and self.stress_proc.poll() is None:
            os.killpg(self.stress_proc.pid, signal.SIGTERM)
            try:
                self.stress_proc.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.stress_proc.pid, signal.SIGKILL)
                self.stress_proc.wait()

    def cyclictest_cmd(self, prio, seconds=None):
        cmd = ["cyclictest", "-m", "-q", "-p", str(prio), "-a", str(self.a.rt_cpu), "-t", "1",
               "-i", str(int(round(self.period_ns / 1000))), "-h", "5000"]
        if seconds:
            cmd += ["-D", f"{int(math.ceil(seconds))}"]
        return cmd

    def parse_cyclictest(self, out, mode, prio):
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
        self.cyclic_hist = h
        return d

    def cyclictest_before(self):
        if shutil.which("cyclictest") is None:
            raise RuntimeError("--cyclictest needs cyclictest (apt-get install rt-tests)")
        s = self.a.cyclictest_s
        log(f"cyclictest before the soak: {' '.join(self.cyclictest_cmd(self.a.priority, s))}")
        r = subprocess.run(self.cyclictest_cmd(self.a.priority, s), capture_output=True, text=True)
        self.cyclic = self.parse_cyclictest(r.stdout, "before", self.a.priority)

    def cyclictest_start_alongside(self):
        if shutil.which("cyclictest") is None:
            raise RuntimeError("--cyclictest needs cyclictest (apt-get install rt-tests)")
        prio = max(1, self.a.priority - 1)
        self.cyclic_prio = prio
        self.cyclic_proc = subprocess.Popen(self.cyclictest_cmd(prio), stdout=subprocess.PIPE,
                                            stderr=subprocess.DEVNULL, text=True)

    def cyclictest_stop_alongside(self):
        p = self.cyclic_proc
        if p is None:
            return
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=30)
        self.cyclic = self.parse_cyclictest(out, "alongside", self.cyclic_prio)
        self.cyclic_proc = None

    # -- schedule
    def new_segment(self, name, t=None):
        t = mono_ns() if t is None else t
        with self.lock:
            if self.ledger.segments:
                self.ledger.segments[-1].t1 = t
            self.ledger.segments.append(Segment(name, t))

    def sample_rss(self):
        srv = self.current_server()
        if srv is None or srv["proc"].poll() is not None:
            return None
        r = rss_kib(srv["pid"])
        if r is not None:
            self.rss_series.append(((mono_ns() - self.t0) / 1e9, r, srv["index"]))
        return r

    def run(self):
        a = self.a
        os.mkfifo(self.fifo)
        open(self.send_log, "w").close()
        if a.netns:
            self.netns = Netns(self.workdir)
            self.netns.create()
            log(f"network namespaces {self.netns.srv} ({self.netns.ip_srv}, {self.netns.if_srv}) and "
                f"{self.netns.ctl} ({self.netns.ip_ctl}, {self.netns.if_ctl}); loss by nftables in {self.netns.ctl}")
        if a.cyclictest == "before":
            self.start_stress()
            self.cyclictest_before()
        else:
            self.start_stress()
        for target in (self.read_recording, self.read_send_log):
            t = threading.Thread(target=target, daemon=True)
            t.start()
            self.threads.append(t)
        srv = self.start_server()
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
        end = self.t0 + int(a.duration * 1e9)
        next_report = self.t0 + int(a.report_every * 1e9)
        next_rss = self.t0
        next_kill = self.t0 + int(a.kill_controller_every * 1e9) if a.kill_controller_every else None
        next_restart = self.t0 + int(a.restart_server_every * 1e9) if a.restart_server_every else None
        loss_steps = list(self.loss_schedule)
        warm_done = False
        while True:
            now = mono_ns()
            if now >= end:
                break
            if not warm_done and now >= self.warmup_end:
                warm_done = True
                self.rss_start = self.sample_rss()
                if a.cyclictest == "alongside":
                    self.cyclictest_start_alongside()
            if now >= next_rss:
                self.sample_rss()
                next_rss += 5_000_000_000
            while loss_steps and now >= self.t0 + int(loss_steps[0][0] * 1e9):
                t_s, pct, must_trip = loss_steps.pop(0)
                self.netns.set_loss(pct)
                self.new_segment(f"loss {pct}%" + (" (trip expected)" if must_trip else ""))
                log(f"[{(now - self.t0) / 1e9:7.1f} s] packet loss {pct}% in and out of the controller's namespace")
                if must_trip:
                    t_until = self.t0 + int((loss_steps[0][0] if loss_steps else a.duration) * 1e9) + 2_000_000_000
                    with self.lock:
                        self.expect.append(["watchdog", now, t_until, True, f"loss {pct}%", False])
            if next_kill and now >= next_kill:
                self.kill_and_restart_controller()
                next_kill += int(a.kill_controller_every * 1e9)
            if next_restart and now >= next_restart:
                self.restart_server()
                next_restart += int(a.restart_server_every * 1e9)
            if now >= next_report:
                self.report(final=False)
                next_report += int(a.report_every * 1e9)
            if self.servers[-1]["proc"].poll() is not None:
                raise RuntimeError(f"pamhild exited ({self.servers[-1]['proc'].returncode}); log "
                                   f"{self.servers[-1]['log']}")
            with self.lock:
                self.ledger.classify()
            time.sleep(0.05)
        self.finish()

    def kill_and_restart_controller(self):
        c = self.controllers[-1]
        t = mono_ns()
        log(f"[{(t - self.t0) / 1e9:7.1f} s] SIGKILL controller pid {c['proc'].pid}; restart in "
            f"{self.a.restart_delay:g} s")
        self.stop_controller(c, signal.SIGKILL)
        log(f"[{(mono_ns() - self.t0) / 1e9:7.1f} s] controller pid {c['proc'].pid} gone")
        # a dead controller trips the watchdog (armed, no command for W): expected,
        # until the new one has reset it (discovery + rest + reset: a few s)
        with self.lock:
            self.expect.append(["watchdog", t, t + int((self.a.restart_delay + 10) * 1e9), False,
                                "controller killed", False])
        time.sleep(self.a.restart_delay)
        self.new_segment(f"controller #{len(self.controllers)}")
        self.start_controller()

    def restart_server(self):
        srv = self.servers[-1]
        how = self.a.restart_server_signal
        if how == "alternate":  # term, kill, term, ...
            how = "term" if len(self.servers) % 2 == 1 else "kill"
        sig = signal.SIGKILL if how == "kill" else signal.SIGTERM
        t = mono_ns()
        log(f"[{(t - self.t0) / 1e9:7.1f} s] {signal.Signals(sig).name} pamhild pid {srv['pid']}; restart in "
            f"{self.a.restart_delay:g} s")
        self.stop_server(srv, sig, query_status=sig == signal.SIGTERM)
        time.sleep(self.a.restart_delay)
        self.new_segment(f"server #{len(self.servers)}")
        self.start_server()

    def finish(self):
        a = self.a
        self.rss_end = self.sample_rss()  # the soak's end, before anything is torn down
        self.final_stop_ns = mono_ns()
        for c in self.controllers:
            self.stop_controller(c)
        time.sleep(max(0.3, 3 * a.watchdog))  # the last commands' window W, recorded
        self.cyclictest_stop_alongside()
        self.rss_after_stop = self.sample_rss()
        srv = self.servers[-1]
        self.stop_server(srv)
        self.stop_event.set()
        # unblock a reader waiting for a writer that never comes
        try:
            fd = os.open(self.fifo, os.O_WRONLY | os.O_NONBLOCK)
            os.close(fd)
        except OSError:
            pass
        for t in self.threads:
            t.join(timeout=30)
        self.stop_stress()
        if self.netns:
            self.loss_drops = self.netns.drops_total + self.netns.dropped()
        with self.lock:
            self.ledger.segments[-1].t1 = self.final_stop_ns
            self.ledger.classify(final=True)
        self.summary = self.build_summary()
        self.report(final=True)
        if a.json:
            with open(a.json, "w") as f:
                json.dump(self.summary, f, indent=1)
            log(f"JSON summary: {a.json}")
        if a.plot:
            self.plot(a.plot)

    def cleanup(self):
        for c in self.controllers:
            if c["proc"].poll() is None:
                c["proc"].kill()
        for s in self.servers:
            if s["proc"].poll() is None:
                s["proc"].kill()
        if self.cyclic_proc and self.cyclic_proc.poll() is None:
            self.cyclic_proc.kill()
        self.stop_stress()
        if self.netns:
            self.netns.delete()
        try:
            os.unlink(self.fifo)
        except OSError:
            pass
        if not self.a.keep:
            shutil.rmtree(self.workdir, ignore_errors=True)

    # -- figures
    def server_figures(self):
        """per incarnation: the final ServerStatus (pamctl), else the last one the controller saw"""
        out = []
        for s in self.servers:
            st = s.get("final_status")
            if st is not None:
                d = {"periods": st["periods"], "overruns": st["overruns"], "missed_periods": st["missed_periods"],
                     "wake_us": st["wake_latency_us"], "compute_us": st["compute_us"],
                     "commands_applied": st["commands_applied"],
                     "commands_superseded": st.get("commands_superseded", 0),
                     "rejected": [st["rejected"][k] for k in REJECTS], "safety_trips": st["safety_trips"],
                     "states_dropped": st["states_dropped"], "rt_scheduling": st["rt_scheduling"], "source": "pamctl"}
            elif s.get("last_status") is not None:
                st = s["last_status"]
                d = {k: st[k] for k in ("periods", "overruns", "missed_periods", "wake_us", "compute_us",
                                        "commands_applied", "rejected", "safety_trips", "states_dropped",
                                        "rt_scheduling")}
                d["commands_superseded"] = st.get("commands_superseded", 0)
                d["source"] = "last ServerStatus seen"
            else:
                d = None
            if d is not None and s.get("summary"):
                sm = s["summary"]  # the exit summary is the last word on the counters
                d.update({"periods": sm["periods"], "overruns": sm["overruns"],
                          "missed_periods": sm["missed_periods"], "commands_applied": sm["commands_applied"],
                          "commands_superseded": sm["commands_superseded"],
                          "safety_trips": sm["safety_trips"], "states_dropped": sm["states_dropped"]})
                d["wake_us"] = dict(d["wake_us"], p50=sm["wake_p50"], p99=sm["wake_p99"], max=sm["wake_max"])
                d["compute_us"] = dict(d["compute_us"], p50=sm["compute_p50"], p99=sm["compute_p99"],
                                       max=sm["compute_max"])
            out.append(d)
        return out

    def classify_trips(self, attach=True):
        """trips with their kind; attach: also list them in their segments (once, at the end)"""
        trips = []
        for w in self.expect:
            w[5] = False
        for tr in self.rec.trips:
            t = tr["t_ns"]
            kind = "unexpected"
            for w in self.expect:
                if not w[5] and w[0] == tr["cause"] and w[1] <= t <= w[2]:
                    w[5] = True
                    kind = "expected (" + w[4] + ")"
                    break
            else:
                if self.final_stop_ns is not None and t >= self.final_stop_ns:
                    kind = "after the end"  # the watchdog sees the controller go
            # did the controller stop writing just before (its core stalled, or it was starved)?
            ctl = max((b - a for a, b in self.ledger.ctl_gaps if a < t and b > t - self.W - 20_000_000), default=0)
            cl = tr.get("cleared_t_ns")
            trips.append(dict(tr, t_s=round((t - self.t0) / 1e9, 3), kind=kind,
                              controller_stall_ms=round(ctl / 1e6, 1),
                              cleared_s=None if cl is None else round((cl - self.t0) / 1e9, 3)))
            seg = self.ledger.segment_at(t) if attach else None
            if seg is not None:
                seg.trips.append({"t_s": round((t - self.t0) / 1e9, 3), "cause": tr["cause"], "kind": kind})
        # a window that opened while the plant was already tripped (by a stall,
        # say) cannot see its trip: the safety layer adds the cause, no new trip
        missed, masked = [], []
        for w in self.expect:
            if w[3] and not w[5]:
                d = {"cause": w[0], "source": w[4], "from_s": round((w[1] - self.t0) / 1e9, 3)}
                (masked if self.rec.tripped_within(w[1] - self.period_ns, w[1] + self.period_ns) else missed).append(d)
        self.expectations_masked = masked
        return trips, missed

    def build_summary(self):
        a = self.a
        L = self.ledger
        rec = self.rec
        figs = self.server_figures()
        valid = [f for f in figs if f]
        main = max(valid, key=lambda f: f["periods"]) if valid else None
        trips, missed = self.classify_trips()
        for seg in L.segments:
            seg.reordered = sum(1 for (t, _, _) in rec.reorder_events
                                if seg.t0 <= t and (seg.t1 is None or t < seg.t1))
        end_lat = Hist()
        end_all_overruns = end_all_borderline = 0
        shifts = []
        for c, f in zip(rec.incarnations, figs + [None] * (len(rec.incarnations) - len(figs))):
            h = c["end_lat"]
            if h.n == 0:
                continue
            shift = 0
            hall = c["end_lat_all"]
            if f and hall.min is not None:
                # anchor: the best period ends wake.min + compute.min after its planned start
                shift = int(round(f["wake_us"]["min"] + f["compute_us"]["min"] - hall.min))
            shifts.append(shift)
            hs = h.shifted(shift)
            for us, n in hs.b.items():
                end_lat.b[us] += n
            end_lat.n += hs.n
            end_lat.over += hs.over
            end_lat.sum += hs.sum
            end_lat.max = hs.max if end_lat.max is None else max(end_lat.max, hs.max)
            end_lat.min = hs.min if end_lat.min is None else min(end_lat.min, hs.min)
            end_all_overruns += c["derived_overruns"]
            end_all_borderline += c["derived_borderline"]
        self.end_lat_hist = end_lat
        ctl_end = [c["end"] for c in self.controllers if c["end"]]
        # a killed controller has no end: its last progress (at most 1 s old) stands in
        ctl_last = [c["end"] or c["progress"] for c in self.controllers if c["end"] or c["progress"]]
        rejected = [0] * len(REJECTS)
        for f in valid:
            for i, v in enumerate(f["rejected"]):
                rejected[i] += v
        expected = sum(1 for t in trips if t["kind"].startswith("expected"))
        unexpected = sum(1 for t in trips if t["kind"] == "unexpected")
        # the RT thread itself did not run for half the watchdog time just before:
        # the machine stalled (hypervisor), not the controller or the DDS path
        after_stall = sum(1 for t in trips if t["kind"] == "unexpected" and
                          max(t["server_stall_ms"], t["controller_stall_ms"]) * 1e6 >= self.W / 2)
        pauses = [(w[1], w[2]) for w in self.expect if w[4] == "controller" and w[0] == "watchdog"]
        gaps = sorted((b - a) / 1e6 for a, b in self.ledger.ctl_gaps
                      if not any(f <= a <= u for f, u in pauses))  # not the pause fault's own silence
        rss_growth = None if self.rss_start is None or self.rss_end is None else self.rss_end - self.rss_start
        s = {
            "duration_s": round((self.final_stop_ns - self.t0) / 1e9, 3),
            "rate_hz": a.rate, "stress": a.stress, "faults": a.faults, "netns": bool(a.netns),
            "rt_cpu": a.rt_cpu, "ctl_cpu": a.ctl_cpu, "priority": a.priority, "ctl_priority": a.ctl_priority,
            "watchdog_s": a.watchdog, "warmup_s": a.warmup,
            "server_incarnations": len(self.servers), "controller_incarnations": len(self.controllers),
            "periods": sum(f["periods"] for f in valid),
            "overruns": sum(f["overruns"] for f in valid),
            "missed_periods": sum(f["missed_periods"] for f in valid),
            "overruns_from_recording": end_all_overruns,
            "overruns_from_recording_borderline": end_all_borderline,
            "wake_latency_us": main["wake_us"] if main else None,
            "compute_us": main["compute_us"] if main else None,
            "period_end_latency_us": dict(end_lat.summary(), anchor_shift_us=shifts,
                                          note="recording t_mono_ns - planned wake = wake latency + compute, after warm-up"),
            "commands_sent": L.sent,
            "commands_applied": L.n["applied"],
            "commands_superseded": L.n["superseded"],
            "commands_blocked": L.n["blocked"],
            "commands_unobserved": L.n["unobserved"],
            "commands_late": L.n["late"],
            "commands_lost": L.n["lost"],
            "commands_reordered": len(rec.reorder_events),
            "commands_applied_twice": rec.duplicates,
            "commands_applied_late": rec.late_applied,
            "commands_stale_sent": L.stale_sent,
            "commands_stale_rejected": L.n["stale_rejected"],
            "commands_stale_applied": L.n["stale_applied"],
            "commands_applied_server": sum(f["commands_applied"] for f in valid),
            "commands_superseded_server": sum(f["commands_superseded"] for f in valid),
            "commands_applied_recording": sum(c["transitions"] for c in rec.incarnations),
            "commands_rejected": dict(zip(REJECTS, rejected), total=sum(rejected)),
            "commands_sent_by_controllers": sum(e["commands_sent"] for e in ctl_end),
            "apply_latency_us": L.lat.summary(),
            "lost_examples": L.lost_examples,
            "states_received": sum(e["states"] for e in ctl_last),
            "states_lost": sum(e["states_lost"] for e in ctl_last),
            "states_dropped": sum(f["states_dropped"] for f in valid),
            "expected_trips": expected,
            "unexpected_trips": unexpected,
            "unexpected_trips_after_stall": after_stall,
            "controller_stalls": {"over_20ms": len(gaps), "over_watchdog": sum(1 for g in gaps if g * 1e6 > self.W),
                                  "max_ms": round(gaps[-1], 1) if gaps else 0.0},
            "server_stalls": {"over_5ms": len(rec.stalls),
                              "max_ms": round(max((g for _, g in rec.stalls), default=0) / 1e6, 1)},
            "expectations_missed": missed,
            "expectations_masked": self.expectations_masked,
            "safety_trips_server": sum(f["safety_trips"] for f in valid),
            "safety_trips_recording": len(trips),
            "trips": trips,
            "controller_ends": ctl_end,
            "rss_first_kib": self.rss_first,
            "rss_start_kib": self.rss_start,
            "rss_end_kib": self.rss_end,
            "rss_after_controller_stop_kib": self.rss_after_stop,
            "rss_max_kib": max((r for _, r, _ in self.rss_series), default=None),
            "rss_growth_kib": rss_growth,
            "rss_series": [[round(t, 1), r, i] for t, r, i in self.rss_series],
            "cyclictest": self.cyclic,
            "recording_rows": rec.rows, "recording_bad_rows": rec.bad_rows,
            "server_incarnation_figures": figs,
            "server_stops": [{"by": sv["stopped_by"], "summary": sv["summary"]} for sv in self.servers],
            "segments": [dict(seg.to_json(self.t0), server_rejected=self.rejected_between(seg.t0, seg.t1))
                         for seg in L.segments],
            "server_recordings": [{"server": c["index"], "rows": c["rows"], "commands_applied": c["transitions"],
                                   "trips": c["trips"],
                                   "from_s": None if c["first_t"] is None else round((c["first_t"] - self.t0) / 1e9, 3),
                                   "to_s": None if c["last_t"] is None else round((c["last_t"] - self.t0) / 1e9, 3),
                                   "first_command_after_s": None if c.get("first_applied_t") is None
                                   else round((c["first_applied_t"] - c["first_t"]) / 1e9, 3),
                                   "first_command_after_start_s": None
                                   if c.get("first_applied_t") is None or c["index"] >= len(self.servers)
                                   else round((c["first_applied_t"] - self.servers[c["index"]]["start_ns"]) / 1e9, 3)}
                                  for c in rec.incarnations],
            "packets_dropped_by_nft": self.loss_drops if a.netns else None,
            "workdir": self.workdir if a.keep else None,
        }
        ct = self.cyclic
        ratios = {}
        if ct and ct.get("samples") and main:
            w = main["wake_us"]
            for k in ("p50", "p99", "max"):
                if ct.get(k):
                    ratios["wake_" + k] = round(w[k] / ct[k], 3)
            if end_lat.n and ct.get("p99"):
                ratios["period_end_p99"] = round(end_lat.pct(0.99) / ct["p99"], 3)
            ratios["overruns_per_million_periods"] = round(1e6 * s["overruns"] / max(1, s["periods"]), 2)
            ratios["cyclictest_over_period_per_million"] = round(1e6 * ct["over_period"] / max(1, ct["samples"]), 2)
        s["ratios"] = ratios
        return s

    def rejected_between(self, t0, t1):
        """the server's rejections by cause between two times (ServerStatus deltas, one server only)"""
        before = [h for h in self.status_hist if h[0] <= t0]
        upto = [h for h in self.status_hist if t1 is None or h[0] <= t1]
        if not upto:
            return None
        b, u = (before[-1] if before else None), upto[-1]
        if b is not None and b[1] != u[1]:
            return None
        base = b[2] if b is not None else [0] * len(REJECTS)
        return {REJECTS[i]: u[2][i] - base[i] for i in range(len(REJECTS)) if u[2][i] - base[i]}

    def report(self, final):
        with self.lock:
            if not final:
                self.ledger.classify()
            L, rec = self.ledger, self.rec
            t = (mono_ns() - self.t0) / 1e9
            figs = self.server_figures()
            st = figs[-1] if figs and figs[-1] else None
            lat = L.lat.summary()
            trips_known = len(rec.trips)
            lines = [f"== pamhil-soak {'final' if final else 'at'} {t:8.1f} s "
                     f"(servers {len(self.servers)}, controllers {len(self.controllers)})"]
            if st:
                lines.append(f"   periods {st['periods']}  overruns {st['overruns']} (skipped {st['missed_periods']})  "
                             f"wake p50/p99/max {st['wake_us']['p50']:.1f}/{st['wake_us']['p99']:.1f}/"
                             f"{st['wake_us']['max']:.1f} us  compute {st['compute_us']['p50']:.1f}/"
                             f"{st['compute_us']['p99']:.1f}/{st['compute_us']['max']:.1f} us")
                lines.append(f"   server: commands applied {st['commands_applied']}  rejected {sum(st['rejected'])} "
                             f"({', '.join(f'{REJECTS[i]} {v}' for i, v in enumerate(st['rejected']) if v) or 'none'})  "
                             f"trips {st['safety_trips']}  states dropped {st['states_dropped']}")
            lines.append(f"   commands sent {L.sent}  applied {L.n['applied']}  superseded {L.n['superseded']}  "
                         f"blocked {L.n['blocked']}  unobserved {L.n['unobserved']}  late {L.n['late']}  "
                         f"lost {L.n['lost']}  "
                         f"reordered {len(rec.reorder_events)}  (classified {sum(L.n.values())}, "
                         f"pending {len(L.pending)})")
            if L.stale_sent:
                lines.append(f"   stale on purpose: sent {L.stale_sent}  rejected {L.n['stale_rejected']}  "
                             f"applied {L.n['stale_applied']}")
            if lat["samples"]:
                lines.append(f"   send -> applied p50/p99/max {lat['p50']:.0f}/{lat['p99']:.0f}/{lat['max']:.0f} us")
            ctl = [c["end"] or c["progress"] for c in self.controllers if c["end"] or c["progress"]]
            rss_now = self.rss_series[-1][1] if self.rss_series else None
            if final:
                n_exp, n_unexp = self.summary["expected_trips"], self.summary["unexpected_trips"]
            else:
                tl, _ = self.classify_trips(attach=False)
                n_exp = sum(1 for x in tl if x["kind"].startswith("expected"))
                n_unexp = sum(1 for x in tl if x["kind"] == "unexpected")
            lines.append(f"   trips seen in the recording {trips_known}  expected {n_exp}  unexpected {n_unexp}"
                         + f"  |  RSS pamhild {rss_now} KiB (first {self.rss_first}, after warm-up {self.rss_start})")
            if not final and ctl:
                lines.append(f"   states received {sum(e['states'] for e in ctl)}  lost (seq gaps) "
                             f"{sum(e['states_lost'] for e in ctl)}")
            if final:
                s = self.summary
                lines.append(f"   states received {s['states_received']}  lost (seq gaps) {s['states_lost']}  "
                             f"dropped by the server {s['states_dropped']}")
                e = s["period_end_latency_us"]
                if e.get("samples"):
                    lines.append(f"   period-end latency (recording, after warm-up) p50/p99/p99.9/max "
                                 f"{e['p50']:.1f}/{e['p99']:.1f}/{e['p999']:.1f}/{e['max']:.1f} us; overruns from "
                                 f"the recording {s['overruns_from_recording']} vs counted {s['overruns']}")
                ct = s["cyclictest"]
                if ct and ct.get("samples"):
                    lines.append(f"   cyclictest ({ct['mode']}, prio {ct['priority']}, cpu {ct['cpu']}) p50/p99/p99.9/max "
                                 f"{ct['p50']:.1f}/{ct['p99']:.1f}/{ct['p999']:.1f}/{ct['max']:.1f} us, "
                                 f"{ct['over_period']} of {ct['samples']} over one period; ratios {s['ratios']}")
                lines.append(f"   RSS start {s['rss_start_kib']} end {s['rss_end_kib']} growth {s['rss_growth_kib']} KiB")
                for seg in s["segments"]:
                    if len(s["segments"]) > 1:
                        lines.append(f"   segment {seg['name']:28} {seg['from_s']:7.1f}-{seg['to_s']:7.1f} s: sent "
                                     f"{seg['commands_sent']} applied {seg['commands_applied']} superseded "
                                     f"{seg['commands_superseded']} blocked {seg['commands_blocked']} unobserved "
                                     f"{seg['commands_unobserved']} late {seg['commands_late']} lost "
                                     f"{seg['commands_lost']} reordered "
                                     f"{seg['commands_reordered']} trips {[t['cause'] + ' ' + t['kind'] for t in seg['trips']]}")
        log("\n".join(lines))

    def plot(self, outdir):
        os.makedirs(outdir, exist_ok=True)
        if shutil.which("gnuplot") is None:
            log("--plot: gnuplot not found, no plots")
            return
        data = os.path.join(outdir, "latency-hist.dat")
        h = self.end_lat_hist
        ct = getattr(self, "cyclic_hist", None)
        keys = sorted(set(h.b) | (set(ct.b) if ct else set()))
        with open(data, "w") as f:
            f.write("# us pamhild_period_end_count cyclictest_count\n")
            for k in keys:
                f.write(f"{k} {h.b.get(k, 0)} {ct.b.get(k, 0) if ct else 0}\n")
        logdata = os.path.join(outdir, "latency-hist-log.dat")
        with open(logdata, "w") as f:  # 16 bins a decade, counts per bin (the whole range, overflows too)
            f.write("# bin_low_us bin_high_us pamhild_count cyclictest_count\n")
            edges = [10 ** (i / 16) for i in range(0, 16 * 6)]
            lo_counts = collections.Counter()
            for src, hist in ((0, h), (1, ct)):
                if hist is None:
                    continue
                for us, n in hist.b.items():
                    lo_counts[(bisect.bisect_right(edges, max(us, 1)) - 1, src)] += n
                if hist.over and hist.max:
                    lo_counts[(bisect.bisect_right(edges, hist.max) - 1, src)] += hist.over
            for i in range(len(edges) - 1):
                a_, b_ = lo_counts[(i, 0)], lo_counts[(i, 1)]
                if a_ or b_:
                    f.write(f"{edges[i]:.2f} {edges[i + 1]:.2f} {a_} {b_}\n")
        rss = os.path.join(outdir, "rss.dat")
        with open(rss, "w") as f:
            f.write("# t_s rss_kib server\n")
            for t, r, i in self.rss_series:
                f.write(f"{t:.1f} {r} {i}\n")
        lat = os.path.join(outdir, "apply-latency-hist.dat")
        with open(lat, "w") as f:
            f.write("# us count (ValveCommand sent -> end of the period that applied it)\n")
            for k in sorted(self.ledger.lat.b):
                f.write(f"{k} {self.ledger.lat.b[k]}\n")
        title = f"pamhil-soak {self.summary['duration_s']:.0f} s, {self.a.rate:g} Hz, stress {self.a.stress}"
        gp = f"""set terminal pngcairo size 1000,600 font ',10'
set output '{outdir}/latency-hist.png'
set title '{title}: latency histograms'
set logscale xy
set xlabel 'latency [us] (16 bins a decade)'
set ylabel 'periods / samples per bin'
plot '{logdata}' using (sqrt($1*$2)):($3>0?$3:1/0) with histeps lw 2 title 'pamhild wake + compute (recording)', \\
     '{logdata}' using (sqrt($1*$2)):($4>0?$4:1/0) with histeps lw 2 title 'cyclictest ({self.cyclic["mode"] if self.cyclic else "none"})'
set output '{outdir}/latency-hist-zoom.png'
unset logscale x
set xlabel 'latency [us] (1 us bins)'
set xrange [0:200]
plot '{data}' using 1:($2>0?$2:1/0) with impulses lw 2 title 'pamhild wake + compute (recording)', \\
     '{data}' using ($1+0.4):($3>0?$3:1/0) with impulses lw 2 title 'cyclictest ({self.cyclic["mode"] if self.cyclic else "none"})'
set output '{outdir}/rss.png'
unset logscale y
set xrange [*:*]
set title '{title}: pamhild resident memory'
set xlabel 'time [s]'
set ylabel 'VmRSS [KiB]'
plot '{rss}' using 1:2 with linespoints title 'pamhild RSS'
set output '{outdir}/apply-latency-hist.png'
set logscale y
set title '{title}: ValveCommand sent -> applied'
set xlabel 'latency [us]'
set ylabel 'commands'
set xrange [0:*]
plot '{lat}' using 1:2 with impulses title 'send -> end of the applying period'
"""
        r = subprocess.run(["gnuplot"], input=gp, capture_output=True, text=True)
        if r.returncode != 0:
            log("gnuplot: " + r.stderr.strip())
        else:
            log(f"plots: {outdir}/latency-hist.png latency-hist-zoom.png rss.png apply-latency-hist.png")


def parse_loss(text):
    """'T:PCT[!],...': from T s on, drop PCT % of the controller's UDP packets
    ('!': a watchdog trip is expected in that segment)"""
    steps = []
    for part in text.split(","):
        m = re.fullmatch(r"\s*([\d.]+)\s*:\s*(\d+)\s*(!?)\s*", part)
        if not m or int(m.group(2)) > 100:
            raise ValueError(f"--loss '{part}': expected T:PCT with PCT in [0, 100], '!' for an expected trip")
        steps.append((float(m.group(1)), int(m.group(2)), m.group(3) == "!"))
    steps.sort()
    return steps


def duration(text):
    """seconds from '60', '60s', '500ms', '10min', '4h' (argparse type)"""
    m = re.fullmatch(r"\s*([\d.]+(?:e[+-]?\d+)?)\s*(ms|s|min|m|h|)\s*", text)
    if not m:
        raise argparse.ArgumentTypeError(f"'{text}': expected a duration like 60, 90s, 10min, 4h")
    return float(m.group(1)) * {"ms": 1e-3, "s": 1.0, "": 1.0, "min": 60.0, "m": 60.0, "h": 3600.0}[m.group(2)]


def parse_args(argv):
    ap = argparse.ArgumentParser(prog="pamhil-soak", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="Every figure is explained in docs/realtime.md.")
    ap.add_argument("--duration", type=duration, default=60.0, help="length of the soak: 60, 90s, 10min, 4h (default 60 s)")
    ap.add_argument("--rate", type=float, default=1000.0, help="pamhild rate_hz (default 1000)")
    ap.add_argument("--stress", type=int, default=0, help="stress-ng --cpu N beside the soak (default 0: none)")
    ap.add_argument("--json", help="write the JSON summary here")
    ap.add_argument("--plot", help="write gnuplot PNGs (latency histograms, RSS, apply latency) into this directory")
    ap.add_argument("--faults", default="separation,bias,pause",
                    help="fault slots between cycles: separation,bias,pause or none")
    ap.add_argument("--fault-every", type=duration, default=60.0, help="seconds between fault slots (default 60)")
    ap.add_argument("--pause", type=float, default=0.3, help="controller pause of the pause fault [s] (> --watchdog)")
    ap.add_argument("--setpoint-hold", type=float, default=2.0, help="seconds per random set point")
    ap.add_argument("--no-lift-lower", action="store_true", help="set points only, no FILL/EXHAUST in the cycle")
    ap.add_argument("--seed", type=int, default=1, help="set-point seed (each controller incarnation adds 1)")
    ap.add_argument("--watchdog", type=float, default=0.1,
                    help="safety.watchdog_timeout_s of pamhild and the window W of the command classes (0.1)")
    ap.add_argument("--max-age-ms", type=float, default=0.0,
                    help="pamhild server.command_max_age_ms (0: off, the server's default)")
    ap.add_argument("--stale-every", type=int, default=0,
                    help="make every Nth command deliberately stale (1 s old): it must be rejected")
    ap.add_argument("--cyclictest", choices=["alongside", "before", "none"], default="alongside",
                    help="baseline: cyclictest on the RT core one priority below pamhild for the whole soak "
                         "after warm-up (default), or before the soak for --cyclictest-s at pamhild's priority")
    ap.add_argument("--cyclictest-s", type=float, default=20.0, help="seconds of cyclictest in 'before' mode")
    ap.add_argument("--report-every", type=duration, default=60.0, help="seconds between progress reports")
    ap.add_argument("--warmup", type=float, default=None,
                    help="seconds before RSS start and the post-warm-up figures (default min(10, duration/6))")
    ap.add_argument("--rt-cpu", type=int, default=1, help="pamhild's RT core (default 1)")
    ap.add_argument("--ctl-cpu", type=int, default=0, help="controller and pamhild's DDS threads (default 0)")
    ap.add_argument("--priority", type=int, default=80, help="pamhild's SCHED_FIFO priority (80)")
    ap.add_argument("--ctl-priority", type=int, default=0, help="controller SCHED_FIFO priority (0: normal)")
    ap.add_argument("--domain", type=int, default=60, help="DDS domain (default 60)")
    ap.add_argument("--rig-id", type=int, default=1)
    ap.add_argument("--kill-controller-every", type=duration, default=0.0,
                    help="SIGKILL the controller every S seconds and start a new one")
    ap.add_argument("--restart-server-every", type=duration, default=0.0,
                    help="stop pamhild every S seconds and start a new one")
    ap.add_argument("--restart-server-signal", choices=["term", "kill", "alternate"], default="term",
                    help="how pamhild is stopped for a restart (alternate: SIGTERM, SIGKILL, ...)")
    ap.add_argument("--restart-delay", type=float, default=0.5, help="seconds between a stop and the new start")
    ap.add_argument("--netns", action="store_true",
                    help="server and controller in two network namespaces joined by a veth pair (root)")
    ap.add_argument("--loss", help="with --netns: 'T:PCT[!],...' packet loss from T s on ('!': trip expected)")
    ap.add_argument("--set", dest="server_set", action="append", default=[],
                    help="extra pamhild --set SECTION.KEY=VALUE (repeatable)")
    ap.add_argument("--keep", help="work directory to keep (logs, send log, controller events)")
    ap.add_argument("--keep-recording", action="store_true",
                    help="with --keep: also a copy of every server recording (recording-N.csv; 250 B a period)")
    ap.add_argument("--pamhild", help="pamhild binary")
    ap.add_argument("--controller", help="pamhil-soak-controller binary")
    ap.add_argument("--pamctl", help="pamctl binary (final ServerStatus)")
    a = ap.parse_args(argv)
    if a.duration <= 0 or a.rate <= 0 or a.watchdog <= 0:
        ap.error("--duration, --rate and --watchdog must be > 0")
    if "pause" in a.faults and a.pause <= a.watchdog:
        ap.error(f"--pause {a.pause:g} must be longer than --watchdog {a.watchdog:g}")
    if a.loss and not a.netns:
        ap.error("--loss needs --netns (loss is made by nftables inside the controller's namespace)")
    if a.loss:
        try:
            parse_loss(a.loss)
        except ValueError as e:
            ap.error(str(e))
    if a.warmup is None:
        a.warmup = min(10.0, a.duration / 6.0)
    a.pamhild = find_program("pamhild", a.pamhild)
    a.controller = find_program("pamhil-soak-controller", a.controller)
    a.pamctl = find_program("pamctl", a.pamctl)
    if not a.pamhild or not a.controller:
        ap.error("cannot find pamhild / pamhil-soak-controller: give --pamhild / --controller")
    return a


def main(argv):
    a = parse_args(argv)
    if a.netns:
        why = Netns.available()
        if why:
            print(f"pamhil-soak: --netns: {why}", file=sys.stderr)
            return EXIT_SKIP
    elif "CYCLONEDDS_URI" not in os.environ:
        xml = loopback_xml()
        if xml is None:
            print("pamhil-soak: CYCLONEDDS_URI is not set and no cyclonedds-loopback.xml was found: refusing to "
                  "run Cyclone DDS with its default config (it would multicast out of the machine)", file=sys.stderr)
            return EXIT_USAGE
        os.environ["CYCLONEDDS_URI"] = "file://" + xml
    soak = Soak(a)

    def on_signal(sig, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_signal)
    try:
        soak.run()
        return EXIT_OK
    except KeyboardInterrupt:
        print("pamhil-soak: interrupted", file=sys.stderr)
        return EXIT_FAIL
    except (RuntimeError, OSError) as e:
        print(f"pamhil-soak: {e}", file=sys.stderr)
        return EXIT_FAIL
    finally:
        soak.cleanup()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
