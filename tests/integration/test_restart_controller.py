#!/usr/bin/env python3
"""test_restart_controller.py - the controller killed (SIGKILL) and restarted
while pamhild runs (issue 6, item 3).

pamhil-soak --kill-controller-every 8 kills pamhil-soak-controller three
times in 32 s and starts a new one 0.5 s later. A dead controller sends
nothing, so the server's watchdog (0.5 s here) trips: that trip is expected
and documented (docs/realtime.md). The new controller is a new DDS writer
(the server's per-writer seq tracker starts a new baseline); its seqs start
at its own CLOCK_MONOTONIC time, above every seq of the one before. It finds
the plant tripped and resets it (arm at rest, SAFETY_RESET) with no manual
step.

Asserts, from pamhil-soak's summary and independently from the kept server
recording against the send log (tests/soak/restart_check.py): every
incarnation's commands reach the plant; no command applied twice or out of
order, within an incarnation or across them; every applied command was
sent; nothing lost; every trip is the expected watchdog trip of a kill (or
follows a stall of the machine) and is cleared by the next controller.

usage: test_restart_controller.py [--domain N] [--soak PATH]
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import check  # noqa: E402

sys.path.insert(0, os.path.join(harness.SOURCE, "tests", "soak"))
from restart_check import check_restarts  # noqa: E402

a = harness.soak_cli(42)

KILLS, EVERY, DURATION = 3, 8.0, 32.0
s, work = harness.run_soak(a, "pamhil-restart-ctl-", DURATION, [
    "--faults", "none", "--no-lift-lower", "--setpoint-hold", "1", "--watchdog", "0.5", "--cyclictest", "none",
    "--kill-controller-every", f"{EVERY:g}", "--restart-delay", "0.5", "--report-every", "100",
    "--keep-recording"])
if s is None:
    harness.finish()
print(f"# trips: {[(t['t_s'], t['cause'], t['kind'], t['cleared_s']) for t in s['trips']]}")
for seg in s["segments"]:
    print(f"#   {seg['name']:16} {seg['from_s']:6.1f}-{seg['to_s']:6.1f} s  sent {seg['commands_sent']:5}  applied "
          f"{seg['commands_applied']:5}  blocked {seg['commands_blocked']:4}  unobserved {seg['commands_unobserved']}  "
          f"lost {seg['commands_lost']}  reordered {seg['commands_reordered']}")

check(s["controller_incarnations"] == KILLS + 1, f"{KILLS + 1} controller incarnations "
      f"({s['controller_incarnations']})")
check(s["server_incarnations"] == 1, "one pamhild all along")
check(s["commands_lost"] == 0, f"no command lost ({s['commands_lost']}: {s['lost_examples'][:3]})")
check(s["commands_reordered"] == 0 and s["commands_applied_twice"] == 0,
      f"none applied out of order or twice ({s['commands_reordered']}, {s['commands_applied_twice']})")
kill_trips = [t for t in s["trips"] if t["kind"] == "expected (controller killed)"]
other = [t for t in s["trips"] if not t["kind"].startswith("expected") and t["kind"] != "after the end"
         and max(t["server_stall_ms"], t["controller_stall_ms"]) * 1e3 < 250]
check(len(kill_trips) == KILLS, f"each kill tripped the watchdog once ({len(kill_trips)} of {KILLS}): expected")
check(all(t["cause"] == "watchdog" for t in kill_trips), "... all of cause watchdog")
check(all(t["cleared_s"] is not None for t in kill_trips),
      f"... each cleared by the next controller without a manual step ({[t['cleared_s'] for t in kill_trips]})")
check(not other, f"no other trip ({other})")
for seg in s["segments"]:
    check(seg["commands_applied"] > 1000, f"{seg['name']}: its commands reach the plant "
          f"({seg['commands_applied']} applied)")

# the independent reading of the recording and the send log
c = check_restarts(work)
print(f"# restart_check: {c}")
check(c["controllers"] == KILLS + 1, f"send log: {KILLS + 1} incarnations ({c['controllers']})")
check(all(n > 1000 for n in c["applied_per_controller"].values()),
      f"recording: every incarnation's commands applied ({c['applied_per_controller']})")
check(c["n_applied_twice"] == 0, f"recording: no seq applied twice ({c['applied_twice']})")
check(c["n_backwards"] == 0, f"recording: seqs of each incarnation strictly increase ({c['backwards']})")
check(c["n_older_controller_after_newer"] == 0,
      f"recording: no command of a killed controller after its successor's ({c['older_controller_after_newer']})")
check(c["n_applied_not_in_log"] <= KILLS,
      f"recording: every applied command was logged as sent, but for at most one per SIGKILL "
      f"({c['applied_not_in_log']})")
check(c["transitions"] == s["commands_applied_recording"], "both readings of the recording agree")
# the soak counts the applied commands it logged as sent; a SIGKILL between
# a command's write and its log line leaves one applied but not logged
# (counted above, at most one per kill)
check(s["commands_applied"] + c["n_applied_not_in_log"] == s["commands_applied_server"]
      == s["commands_applied_recording"],
      f"applied counted alike: {s['commands_applied']} logged + {c['n_applied_not_in_log']} applied but "
      f"not logged (SIGKILL) / server {s['commands_applied_server']} / recording "
      f"{s['commands_applied_recording']}")
harness.finish()
