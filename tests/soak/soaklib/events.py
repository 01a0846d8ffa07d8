"""events.py - the controller's event log (its JSON lines on stdout) and the
trip accounting: the windows in which a trip of a cause is expected (the
controller's own faults, a controller kill, a loss segment marked '!'), and
the recording's trips classified against them."""

from .common import REJECTS


class EventLog:
    def __init__(self, window_ns, period_ns):
        self.W = window_ns
        self.period_ns = period_ns
        self.expect = []       # [cause, from, until, must, source, used]
        self.status_hist = []  # (t, server, rejected[], commands_applied) of every ServerStatus seen
        self.expectations_masked = []

    def expect_trip(self, cause, t_from, t_until, must, source):
        """must: the window is missed (reported) if no trip of that cause falls in it"""
        self.expect.append([cause, t_from, t_until, must, source, False])

    def on_controller_event(self, c, ev, srv):
        kind = ev.get("ev")
        if kind == "status":
            if srv is not None:
                srv["last_status"] = ev
                self.status_hist.append((ev["t_ns"], srv["index"], ev["rejected"], ev["commands_applied"]))
        elif kind == "expect":
            self.expect_trip(ev["cause"], ev["t_ns"], ev["until_ns"], True, "controller")
        elif kind == "end":
            c["end"] = ev
        elif kind == "progress":
            c["progress"] = ev
        elif kind in ("trip", "fault", "server_cmd", "recovered", "server_restart", "reset_gave_up", "start"):
            c["events"].append(ev)

    def controller_pauses(self):
        """the pause fault's own silences (from, until)"""
        return [(w[1], w[2]) for w in self.expect if w[4] == "controller" and w[0] == "watchdog"]

    def classify_trips(self, rec, ledger, t0, final_stop_ns, attach=True):
        """trips with their kind; attach: also list them in their segments (once, at the end)"""
        trips = []
        for w in self.expect:
            w[5] = False
        for tr in rec.trips:
            t = tr["t_ns"]
            kind = self._claim_window(tr["cause"], t)
            if kind is None:
                # the watchdog sees the controller go
                kind = "after the end" if final_stop_ns is not None and t >= final_stop_ns else "unexpected"
            # did the controller stop writing just before (its core stalled, or it was starved)?
            ctl = max((b - a for a, b in ledger.ctl_gaps if a < t and b > t - self.W - 20_000_000), default=0)
            cl = tr.get("cleared_t_ns")
            trips.append(dict(tr, t_s=round((t - t0) / 1e9, 3), kind=kind,
                              controller_stall_ms=round(ctl / 1e6, 1),
                              cleared_s=None if cl is None else round((cl - t0) / 1e9, 3)))
            seg = ledger.segment_at(t) if attach else None
            if seg is not None:
                seg.trips.append({"t_s": round((t - t0) / 1e9, 3), "cause": tr["cause"], "kind": kind})
        missed, self.expectations_masked = self._unclaimed_windows(rec, t0)
        return trips, missed

    def _claim_window(self, cause, t):
        """the kind of a trip that an unused window of its cause contains, else None"""
        for w in self.expect:
            if not w[5] and w[0] == cause and w[1] <= t <= w[2]:
                w[5] = True
                return "expected (" + w[4] + ")"
        return None

    def _unclaimed_windows(self, rec, t0):
        """(missed, masked): the windows that had to see a trip and did not. A
        window that opened while the plant was already tripped (by a stall,
        say) cannot see its trip: the safety layer adds the cause, no new trip"""
        missed, masked = [], []
        for w in self.expect:
            if w[3] and not w[5]:
                d = {"cause": w[0], "source": w[4], "from_s": round((w[1] - t0) / 1e9, 3)}
                (masked if rec.tripped_within(w[1] - self.period_ns, w[1] + self.period_ns) else missed).append(d)
        return missed, masked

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
