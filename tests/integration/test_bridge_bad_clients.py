#!/usr/bin/env python3
"""pamhil-bridge against bad clients, with pamhild at 10 kHz (issue 12).

Malformed JSON, a non-object, no op, unknown ops, an op of a capability the
bridge lacks, subscribes to channels that do not exist or with bad fields,
binary garbage, truncated binary ops, invalid UTF-8, a message over the
size bound: each gets a status op of level error (counted in /bridge/stats)
and the connection stays. A WebSocket without the Foxglove subprotocol is
refused. A client that subscribes to the 10 kHz PlantState and never reads
has its queue held at --queue-bytes and its drops counted, while the good
client keeps receiving. 50 clients connect and leave (gracefully, abruptly,
mid-handshake); the bridge serves on, and its resident memory after is
within 16 MiB of before (before/after printed)."""
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from harness import Bridge, Server, check, finish, js_ready, node  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 75
port = 18700 + domain
QUEUE = 65536
js_ready()

srv = Server(["--rate", "10000"], domain)
if not check(srv.wait_ready(), "pamhild (10 kHz) started"):
    finish()
br = Bridge(domain, port, ["--queue-bytes", str(QUEUE)])
if not check(br.wait_ready(), "pamhil-bridge started"):
    srv.stop()
    finish()
rss0 = br.rss_kb()
r = node("bad_clients.mjs", br.url, 1, QUEUE, timeout=400)
rss1 = br.rss_kb()
check(r is not None, "the bad clients ran to the end")
if r is not None:
    for c in r["cases"]:
        check(c["status"] is not None, f"{c['what']}: status error '{c['status']}'")
    check(r["bad_still_open"], "the connection of the bad requests stays open")
    n_bad = len(r["cases"])
    grew = r["stats_after"]["malformed"] - r["stats_before"]["malformed"]
    check(grew >= n_bad, f"/bridge/stats counted {grew} malformed requests (>= {n_bad})")
    ns = r["no_subprotocol"]
    check(not ns["opened"] or (ns["closed"] and ns["texts"] == 0),
          f"no subprotocol: refused ({ns['error'] or 'closed'})")
    slow = r["slow"]
    print(f"# the slow client: {slow['dropped']} dropped, {slow['queued_bytes']} bytes queued", flush=True)
    check(slow["dropped"] > 1000, f"the never-reading client's drops counted: {slow['dropped']}")
    check(slow["queued_bytes"] <= QUEUE + 65536,
          f"its queue held at the bound: {slow['queued_bytes']} bytes (data bound {QUEUE})")
    check(r["good_states_while_slow"] > 1000,
          f"the good client got {r['good_states_while_slow']} states in 1 s meanwhile")
    ch = r["churn"]
    check(ch["served"] == 40 and ch["errors"] == 0, f"40 of the 50 came, got a state and left; "
          f"10 left mid-handshake ({ch['errors']} errors)")
    check(r["good_states_after"] > 1000, f"the good client served after the churn: {r['good_states_after']}/s")
    check(r["stats_after"]["clients_total"] - r["stats_before"]["clients_total"] >= 42,
          f"clients counted: {r['stats_after']['clients_total']}")
    a, b = r["stats_before"]["rss_kB"], r["stats_after"]["rss_kB"]
    print(f"# bridge RSS: {rss0} kB at start, {a} kB before the bad clients, {r['rss_with_slow']} kB with "
          f"the slow client, {b} kB after the 50 (ps: {rss1} kB)", flush=True)
    check(b - a <= 16 * 1024, f"RSS after the churn {b} kB within 16 MiB of before {a} kB")
check(br.alive(), "pamhil-bridge still running")
br.stop()
srv.stop()
check(br.returncode == 0, f"pamhil-bridge exit status {br.returncode}")
if br.returncode != 0:
    br.dump()
finish()
