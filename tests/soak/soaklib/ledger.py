"""ledger.py - every command the controllers sent, classified against the
recording into the classes of pamhil-soak's help (applied, superseded,
blocked, unobserved, late, lost, stale), in total and per segment."""
import collections

from .hist import Hist

CLASSIFY_MARGIN_NS = 2_000_000_000  # classify a command once the recording is this far past sent + W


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
