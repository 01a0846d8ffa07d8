#!/usr/bin/env python3
"""test_soak_short.py - the bounded soak (about 60 s) of issue 6: pamhild on
core 1, pamhil-soak-controller on core 0, cyclictest beside pamhild one
priority below it, every fault slot once (separation, bias, pause) and every
500th command deliberately stale. Asserts on loopback: no command lost,
reordered or applied twice; every command counted by both sides alike; no
unexpected safety trip (one that follows a stall of the RT thread itself,
i.e. of the whole machine, is reported, not failed); the expected trips
come; every period recorded and every overrun counted; pamhild's RSS grows
by less than 1 MiB after warm-up. Timing is reported as ratios to cyclictest,
never asserted.

usage: test_soak_short.py [--domain N] [--soak PATH] [--duration S]
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import check  # noqa: E402

a = harness.soak_cli(40, ("--duration", float, 60.0))

s, work = harness.run_soak(a, "pamhil-soak-test-", a.duration, [
    "--fault-every", "0", "--setpoint-hold", "1", "--report-every", "30", "--warmup", "10",
    "--max-age-ms", "50", "--stale-every", "500"])
if s is None:
    harness.finish()

keys = ["periods", "overruns", "commands_sent", "commands_applied", "commands_lost", "commands_reordered",
        "unexpected_trips", "rss_start_kib", "rss_end_kib", "wake_latency_us", "compute_us", "states_lost",
        "expected_trips", "cyclictest"]
check(all(k in s for k in keys), "JSON has the keys of the issue: " + ", ".join(keys))
check(all(k in s["wake_latency_us"] for k in ("p50", "p99", "max")), "wake_latency_us has p50, p99, max")

print(f"# periods {s['periods']} overruns {s['overruns']} (from the recording {s['overruns_from_recording']}) "
      f"skipped {s['missed_periods']}")
print(f"# wake p50/p99/max {s['wake_latency_us']['p50']:.1f}/{s['wake_latency_us']['p99']:.1f}/"
      f"{s['wake_latency_us']['max']:.1f} us; cyclictest {s['cyclictest']}; ratios {s['ratios']}")
print(f"# commands sent {s['commands_sent']} applied {s['commands_applied']} superseded {s['commands_superseded']} "
      f"blocked {s['commands_blocked']} late {s['commands_late']} lost {s['commands_lost']} "
      f"unobserved {s['commands_unobserved']} reordered {s['commands_reordered']}")
print(f"# send -> applied {s['apply_latency_us']}; states lost {s['states_lost']} of {s['states_received']}")
print("# trips (t, cause, kind, RT-thread stall ms, controller stall ms): "
      f"{[(t['t_s'], t['cause'], t['kind'], t['server_stall_ms'], t['controller_stall_ms']) for t in s['trips']]}")
print(f"# stalls: controller {s['controller_stalls']}, RT thread {s['server_stalls']}")
print(f"# RSS first {s['rss_first_kib']} start {s['rss_start_kib']} end {s['rss_end_kib']} KiB")

# commands: nothing lost, nothing out of order, each counted alike on both sides
check(s["commands_sent"] > 0.25 * a.duration * s["rate_hz"], f"commands were sent ({s['commands_sent']})")
check(s["commands_sent"] == s["commands_sent_by_controllers"],
      f"the send log has every command the controller counted ({s['commands_sent']} = "
      f"{s['commands_sent_by_controllers']})")
classes = ["applied", "superseded", "blocked", "unobserved", "late", "lost", "stale_rejected", "stale_applied"]
check(sum(s["commands_" + k] for k in classes) == s["commands_sent"], "every command sent is classified once")
check(s["commands_lost"] == 0, f"no command lost ({s['commands_lost']}; examples {s['lost_examples'][:3]})")
check(s["commands_reordered"] == 0, f"no command applied out of order ({s['commands_reordered']})")
check(s["commands_applied_twice"] == 0, f"no command applied twice ({s['commands_applied_twice']})")
check(s["commands_applied"] == s["commands_applied_recording"] == s["commands_applied_server"],
      f"commands applied: per command {s['commands_applied']} = recording transitions "
      f"{s['commands_applied_recording']} = server counter {s['commands_applied_server']}")
check(s["commands_applied"] > 0.5 * s["commands_sent"],
      f"most commands reach the plant on loopback ({s['commands_applied']} of {s['commands_sent']})")
check(s["commands_unobserved"] == 0, f"every command's window was recorded ({s['commands_unobserved']})")
# deliberately stale commands (1 s old, command_max_age_ms 50): all refused, and counted
check(s["commands_stale_sent"] > 0 and s["commands_stale_applied"] == 0
      and s["commands_stale_rejected"] == s["commands_stale_sent"],
      f"stale commands: sent {s['commands_stale_sent']}, rejected {s['commands_stale_rejected']}, "
      f"applied {s['commands_stale_applied']}")
check(s["commands_rejected"]["stale"] >= s["commands_stale_sent"],
      f"the server counted them as 'stale' ({s['commands_rejected']['stale']}; more are commands that "
      f"arrived > 50 ms late)")

# safety: the faults' trips come, nothing else trips
real_unexpected = s["unexpected_trips"] - s["unexpected_trips_after_stall"]
check(real_unexpected == 0, f"no unexpected safety trip ({s['unexpected_trips']}, of which "
      f"{s['unexpected_trips_after_stall']} right after the RT thread or the controller stalled for >= W/2)")
if s["unexpected_trips_after_stall"]:
    print("WARNING: the machine stalled long enough to trip the watchdog; see the trips above")
causes = sorted(t["cause"] for t in s["trips"] if t["kind"].startswith("expected"))
masked = sorted(m["cause"] for m in s["expectations_masked"])
came = all(c in causes or c in masked for c in ("load_separation", "watchdog"))
stalled = (s["controller_stalls"]["max_ms"] * 1e-3 >= 0.5 * s["watchdog_s"]
           or s["server_stalls"]["max_ms"] * 1e-3 >= 0.5 * s["watchdog_s"])
if stalled and not came:
    # a stall trip during a fault's approach abandons that fault until the next cycle,
    # which may not fit in the run: reported, not failed
    print(f"WARNING: the machine stalled (controller {s['controller_stalls']}, RT thread {s['server_stalls']}); "
          f"not every fault's trip fitted in the run: {causes}")
else:
    check(came, f"the expected trips came: separation and controller pause ({causes}; masked by an earlier "
          f"trip still in force: {masked})")
check(not s["expectations_missed"], f"no expected trip missing ({s['expectations_missed']})")
check(s["safety_trips_server"] == s["safety_trips_recording"],
      f"trips: server counter {s['safety_trips_server']} = recording {s['safety_trips_recording']}")

# timing: every period recorded, every overrun counted and reported
check(s["recording_rows"] == s["periods"], f"every period recorded ({s['recording_rows']} rows, "
      f"{s['periods']} periods)")
# a period that ended within 50 us of the next wake may be judged either way from the
# recording (its times are known to a few us): those bound the difference
diff = abs(s["overruns_from_recording"] - s["overruns"])
check(diff <= 2 + s["overruns_from_recording_borderline"],
      f"overruns counted by pamhild ({s['overruns']}) match the recording's late periods "
      f"({s['overruns_from_recording']}, {s['overruns_from_recording_borderline']} of them or others "
      f"within 50 us of the next wake)")
check(s["cyclictest"] is not None and s["cyclictest"]["samples"] > 0, "cyclictest ran beside the soak")
print(f"# PlantStates lost (seq gaps, best effort: reported, not asserted) {s['states_lost']} of {s['states_received']}")

# memory
growth = s["rss_end_kib"] - s["rss_start_kib"]
check(growth < 1024, f"pamhild RSS growth after warm-up {growth} KiB < 1024 KiB "
      f"({s['rss_start_kib']} -> {s['rss_end_kib']})")
harness.finish()
