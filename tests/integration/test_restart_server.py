#!/usr/bin/env python3
"""test_restart_server.py - pamhild restarted while the controller runs
(issue 6, item 3).

pamhil-soak --restart-server-every 12 --restart-server-signal alternate
stops pamhild at 12 s with SIGTERM (a clean stop: safe valve, recording
flushed) and at 24 s with SIGKILL (a crash: the recording's buffered tail is
lost), and starts a new one 0.5 s later each time. The controller keeps
running: it notices the new server by its period index starting again,
drops any recovery and goes on; the new server starts NORMAL with an unarmed
watchdog, so no reset is needed and no trip is expected.

Asserts: one controller all along, three servers, each of which gets the
controller's commands applied without a manual step (and how soon is
reported); no trip; from pamhil-soak's summary and independently from the
recordings against the send log (tests/soak/restart_check.py): no command
applied twice or out of order, also across the servers (a new server never
applies a command older than one its predecessor applied), every applied
command was sent, nothing lost (commands sent while no server ran are
'unobserved').

usage: test_restart_server.py [--domain N] [--soak PATH]
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import check  # noqa: E402

sys.path.insert(0, os.path.join(harness.SOURCE, "tests", "soak"))
from restart_check import check_restarts  # noqa: E402

a = harness.soak_cli(43)

RESTARTS, EVERY, DURATION = 2, 12.0, 36.0
s, work = harness.run_soak(a, "pamhil-restart-srv-", DURATION, [
    "--faults", "none", "--no-lift-lower", "--setpoint-hold", "1", "--watchdog", "0.5", "--cyclictest", "none",
    "--restart-server-every", f"{EVERY:g}", "--restart-server-signal", "alternate", "--restart-delay", "0.5",
    "--report-every", "100", "--keep-recording"])
if s is None:
    harness.finish()
print(f"# server stops: {[x['by'] for x in s['server_stops']]}")
print(f"# server recordings: {s['server_recordings']}")
print(f"# trips: {[(t['t_s'], t['cause'], t['kind']) for t in s['trips']]}")
print(f"# controller: {s['controller_ends']}")
for seg in s["segments"]:
    print(f"#   {seg['name']:12} {seg['from_s']:6.1f}-{seg['to_s']:6.1f} s  sent {seg['commands_sent']:5}  applied "
          f"{seg['commands_applied']:5}  superseded {seg['commands_superseded']}  unobserved "
          f"{seg['commands_unobserved']}  lost {seg['commands_lost']}  reordered {seg['commands_reordered']}")

check(s["server_incarnations"] == RESTARTS + 1, f"{RESTARTS + 1} pamhild incarnations ({s['server_incarnations']})")
check([x["by"] for x in s["server_stops"]] == ["SIGTERM", "SIGKILL", "SIGTERM"],
      "stopped by SIGTERM, SIGKILL, then SIGTERM at the end")
check(s["controller_incarnations"] == 1, "one controller all along")
ends = s["controller_ends"]
check(len(ends) == 1 and ends[0]["server_restarts"] == RESTARTS,
      f"the controller saw {RESTARTS} new servers ({ends[0]['server_restarts'] if ends else None})")
recs = s["server_recordings"]
check(len(recs) == RESTARTS + 1 and all(x["commands_applied"] > 1000 for x in recs),
      f"every server applies the controller's commands without a manual step "
      f"({[x['commands_applied'] for x in recs]}; first command {[x['first_command_after_s'] for x in recs]} s "
      f"after the server's first period)")
trips = [t for t in s["trips"] if t["kind"] != "after the end"
         and max(t["server_stall_ms"], t["controller_stall_ms"]) * 1e3 < 250]
check(not trips, f"no trip, no reset needed ({trips})")
check(s["commands_lost"] == 0, f"no command lost ({s['commands_lost']}: {s['lost_examples'][:3]})")
check(s["commands_reordered"] == 0 and s["commands_applied_twice"] == 0,
      f"none applied out of order or twice, across the servers too ({s['commands_reordered']}, "
      f"{s['commands_applied_twice']})")
check(s["commands_unobserved"] > 0, f"commands sent while no server ran are 'unobserved' "
      f"({s['commands_unobserved']})")

c = check_restarts(work)
print(f"# restart_check: {c}")
check(c["servers"] == RESTARTS + 1 and all(n > 1000 for n in c["applied_per_server"].values()),
      f"recordings: commands applied by every server ({c['applied_per_server']})")
check(c["n_applied_twice"] == 0, f"recordings: no seq applied twice ({c['applied_twice']})")
check(c["n_backwards"] == 0, f"recordings: the applied seqs strictly increase over every server ({c['backwards']})")
check(c["n_applied_not_in_log"] == 0, f"recordings: every applied command was sent ({c['applied_not_in_log']})")
check(c["transitions"] == s["commands_applied_recording"], "both readings of the recordings agree")
harness.finish()
