"""report.py - the text report, every --report-every seconds and at the end."""

from .common import REJECTS, log, mono_ns
from .summary import server_figures


def report(soak, final):
    with soak.lock:
        if not final:
            soak.ledger.classify()
        L, rec = soak.ledger, soak.rec
        t = (mono_ns() - soak.t0) / 1e9
        figs = server_figures(soak.procs.servers)
        st = figs[-1] if figs and figs[-1] else None
        lines = [f"== pamhil-soak {'final' if final else 'at'} {t:8.1f} s "
                 f"(servers {len(soak.procs.servers)}, controllers {len(soak.procs.controllers)})"]
        if st:
            lines += _server_lines(st)
        lines += _command_lines(L, rec)
        lines.append(_trip_line(soak, final))
        if final:
            lines += _final_lines(soak.summary)
        else:
            ctl = [c["end"] or c["progress"] for c in soak.procs.controllers if c["end"] or c["progress"]]
            if ctl:
                lines.append(f"   states received {sum(e['states'] for e in ctl)}  lost (seq gaps) "
                             f"{sum(e['states_lost'] for e in ctl)}")
    log("\n".join(lines))


def _server_lines(st):
    return [f"   periods {st['periods']}  overruns {st['overruns']} (skipped {st['missed_periods']})  "
            f"wake p50/p99/max {st['wake_us']['p50']:.1f}/{st['wake_us']['p99']:.1f}/"
            f"{st['wake_us']['max']:.1f} us  compute {st['compute_us']['p50']:.1f}/"
            f"{st['compute_us']['p99']:.1f}/{st['compute_us']['max']:.1f} us",
            f"   server: commands applied {st['commands_applied']}  rejected {sum(st['rejected'])} "
            f"({', '.join(f'{REJECTS[i]} {v}' for i, v in enumerate(st['rejected']) if v) or 'none'})  "
            f"trips {st['safety_trips']}  states dropped {st['states_dropped']}"]


def _command_lines(L, rec):
    lines = [f"   commands sent {L.sent}  applied {L.n['applied']}  superseded {L.n['superseded']}  "
             f"blocked {L.n['blocked']}  unobserved {L.n['unobserved']}  late {L.n['late']}  "
             f"lost {L.n['lost']}  "
             f"reordered {len(rec.reorder_events)}  (classified {sum(L.n.values())}, "
             f"pending {len(L.pending)})"]
    if L.stale_sent:
        lines.append(f"   stale on purpose: sent {L.stale_sent}  rejected {L.n['stale_rejected']}  "
                     f"applied {L.n['stale_applied']}")
    lat = L.lat.summary()
    if lat["samples"]:
        lines.append(f"   send -> applied p50/p99/max {lat['p50']:.0f}/{lat['p99']:.0f}/{lat['max']:.0f} us")
    return lines


def _trip_line(soak, final):
    rss_now = soak.rss_series[-1][1] if soak.rss_series else None
    if final:
        n_exp, n_unexp = soak.summary["expected_trips"], soak.summary["unexpected_trips"]
    else:
        tl, _ = soak.events.classify_trips(soak.rec, soak.ledger, soak.t0, soak.final_stop_ns, attach=False)
        n_exp = sum(1 for x in tl if x["kind"].startswith("expected"))
        n_unexp = sum(1 for x in tl if x["kind"] == "unexpected")
    return (f"   trips seen in the recording {len(soak.rec.trips)}  expected {n_exp}  unexpected {n_unexp}"
            + f"  |  RSS pamhild {rss_now} KiB (first {soak.rss_first}, after warm-up {soak.rss_start})")


def _final_lines(s):
    lines = [f"   states received {s['states_received']}  lost (seq gaps) {s['states_lost']}  "
             f"dropped by the server {s['states_dropped']}"]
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
    return lines
