"""recording.py - the server's recording, read period by period from its FIFO:
applied command transitions, trips, coverage and the period-end latency
derived from the period grid."""
import bisect
import collections

from .common import CAUSES
from .hist import Hist

OVERRUN_BORDER_NS = 50_000  # periods ending within 50 us of the next wake: either way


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
