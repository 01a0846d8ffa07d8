"""hist.py - latency histograms with exact percentiles (whole microseconds)."""
import collections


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
