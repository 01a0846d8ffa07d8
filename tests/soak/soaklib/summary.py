"""summary.py - the figures at the end of a soak: each server incarnation's
counters, the period-end latency of the recording, and the JSON summary
(its keys are read by the integration tests and docs/realtime.md)."""

from .common import REJECTS
from .hist import Hist


def server_figures(servers):
    """per incarnation: the final ServerStatus (pamctl), else the last one the controller saw"""
    out = []
    for s in servers:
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


def period_end_latency(rec, figs):
    """the recording's period-end latencies of all incarnations, each anchored
    on its ServerStatus minima: (histogram, overruns, borderline, shifts)"""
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
    return end_lat, end_all_overruns, end_all_borderline, shifts


def ratios(ct, main, end_lat, s):
    """pamhild's figures over cyclictest's (empty without a baseline)"""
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
    return ratios


def build_summary(soak):
    """the JSON summary; sets soak.end_lat_hist (the plots')"""
    rec = soak.rec
    figs = server_figures(soak.procs.servers)
    valid = [f for f in figs if f]
    main = max(valid, key=lambda f: f["periods"]) if valid else None
    trips, missed = soak.events.classify_trips(rec, soak.ledger, soak.t0, soak.final_stop_ns)
    for seg in soak.ledger.segments:
        seg.reordered = sum(1 for (t, _, _) in rec.reorder_events
                            if seg.t0 <= t and (seg.t1 is None or t < seg.t1))
    end_lat, end_overruns, end_borderline, shifts = period_end_latency(rec, figs)
    soak.end_lat_hist = end_lat
    s = dict(_setup(soak))
    s.update(_timing(valid, main, end_lat, end_overruns, end_borderline, shifts))
    s.update(_commands(soak, valid))
    s.update(_states_and_trips(soak, valid, trips, missed))
    s.update(_memory(soak))
    s.update(_incarnations(soak, figs))
    s["ratios"] = ratios(soak.cyclic.result, main, end_lat, s)
    return s


def _setup(soak):
    a = soak.a
    return {
        "duration_s": round((soak.final_stop_ns - soak.t0) / 1e9, 3),
        "rate_hz": a.rate, "stress": a.stress, "faults": a.faults, "netns": bool(a.netns),
        "rt_cpu": a.rt_cpu, "ctl_cpu": a.ctl_cpu, "priority": a.priority, "ctl_priority": a.ctl_priority,
        "watchdog_s": a.watchdog, "warmup_s": a.warmup,
        "server_incarnations": len(soak.procs.servers), "controller_incarnations": len(soak.procs.controllers),
    }


def _timing(valid, main, end_lat, end_overruns, end_borderline, shifts):
    return {
        "periods": sum(f["periods"] for f in valid),
        "overruns": sum(f["overruns"] for f in valid),
        "missed_periods": sum(f["missed_periods"] for f in valid),
        "overruns_from_recording": end_overruns,
        "overruns_from_recording_borderline": end_borderline,
        "wake_latency_us": main["wake_us"] if main else None,
        "compute_us": main["compute_us"] if main else None,
        "period_end_latency_us": dict(end_lat.summary(), anchor_shift_us=shifts,
                                      note="recording t_mono_ns - planned wake = wake latency + compute, after warm-up"),
    }


def _commands(soak, valid):
    L, rec = soak.ledger, soak.rec
    ctl_end = [c["end"] for c in soak.procs.controllers if c["end"]]
    rejected = [0] * len(REJECTS)
    for f in valid:
        for i, v in enumerate(f["rejected"]):
            rejected[i] += v
    return {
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
    }


def _states_and_trips(soak, valid, trips, missed):
    rec, W = soak.rec, soak.W
    ctl_end = [c["end"] for c in soak.procs.controllers if c["end"]]
    # a killed controller has no end: its last progress (at most 1 s old) stands in
    ctl_last = [c["end"] or c["progress"] for c in soak.procs.controllers if c["end"] or c["progress"]]
    expected = sum(1 for t in trips if t["kind"].startswith("expected"))
    unexpected = sum(1 for t in trips if t["kind"] == "unexpected")
    # the RT thread itself did not run for half the watchdog time just before:
    # the machine stalled (hypervisor), not the controller or the DDS path
    after_stall = sum(1 for t in trips if t["kind"] == "unexpected" and
                      max(t["server_stall_ms"], t["controller_stall_ms"]) * 1e6 >= W / 2)
    pauses = soak.events.controller_pauses()
    gaps = sorted((b - a) / 1e6 for a, b in soak.ledger.ctl_gaps
                  if not any(f <= a <= u for f, u in pauses))  # not the pause fault's own silence
    return {
        "states_received": sum(e["states"] for e in ctl_last),
        "states_lost": sum(e["states_lost"] for e in ctl_last),
        "states_dropped": sum(f["states_dropped"] for f in valid),
        "expected_trips": expected,
        "unexpected_trips": unexpected,
        "unexpected_trips_after_stall": after_stall,
        "controller_stalls": {"over_20ms": len(gaps), "over_watchdog": sum(1 for g in gaps if g * 1e6 > W),
                              "max_ms": round(gaps[-1], 1) if gaps else 0.0},
        "server_stalls": {"over_5ms": len(rec.stalls),
                          "max_ms": round(max((g for _, g in rec.stalls), default=0) / 1e6, 1)},
        "expectations_missed": missed,
        "expectations_masked": soak.events.expectations_masked,
        "safety_trips_server": sum(f["safety_trips"] for f in valid),
        "safety_trips_recording": len(trips),
        "trips": trips,
        "controller_ends": ctl_end,
    }


def _memory(soak):
    rss_growth = None if soak.rss_start is None or soak.rss_end is None else soak.rss_end - soak.rss_start
    return {
        "rss_first_kib": soak.rss_first,
        "rss_start_kib": soak.rss_start,
        "rss_end_kib": soak.rss_end,
        "rss_after_controller_stop_kib": soak.rss_after_stop,
        "rss_max_kib": max((r for _, r, _ in soak.rss_series), default=None),
        "rss_growth_kib": rss_growth,
        "rss_series": [[round(t, 1), r, i] for t, r, i in soak.rss_series],
        "cyclictest": soak.cyclic.result,
    }


def _incarnations(soak, figs):
    a, rec, t0 = soak.a, soak.rec, soak.t0
    servers = soak.procs.servers
    return {
        "recording_rows": rec.rows, "recording_bad_rows": rec.bad_rows,
        "server_incarnation_figures": figs,
        "server_stops": [{"by": sv["stopped_by"], "summary": sv["summary"]} for sv in servers],
        "segments": [dict(seg.to_json(t0), server_rejected=soak.events.rejected_between(seg.t0, seg.t1))
                     for seg in soak.ledger.segments],
        "server_recordings": [_server_recording(c, servers, t0) for c in rec.incarnations],
        "packets_dropped_by_nft": soak.loss_drops if a.netns else None,
        "workdir": soak.workdir if a.keep else None,
    }


def _server_recording(c, servers, t0):
    return {"server": c["index"], "rows": c["rows"], "commands_applied": c["transitions"],
            "trips": c["trips"],
            "from_s": None if c["first_t"] is None else round((c["first_t"] - t0) / 1e9, 3),
            "to_s": None if c["last_t"] is None else round((c["last_t"] - t0) / 1e9, 3),
            "first_command_after_s": None if c.get("first_applied_t") is None
            else round((c["first_applied_t"] - c["first_t"]) / 1e9, 3),
            "first_command_after_start_s": None
            if c.get("first_applied_t") is None or c["index"] >= len(servers)
            else round((c["first_applied_t"] - servers[c["index"]]["start_ns"]) / 1e9, 3)}
