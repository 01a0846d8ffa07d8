#!/usr/bin/env python3
"""test_netns_loss.py - network faults between namespaces (issue 6, item 2).

pamhil-soak --netns puts pamhild and the controller in two network
namespaces joined by a veth pair, Cyclone pinned to each end (no multicast,
peers = both addresses), and drops packets with nftables inside the
controller's namespace ('numgen random mod 100 < N drop', no netem here).
The loss schedule: 0 % (baseline), 10 %, 30 %, 100 % for 2 s (a blackout
longer than the watchdog), 0 % again. With --watchdog 0.5 (the tests' value:
the point here is the network, not the machine's 100 ms stalls).

Asserts: the loss was real (nft counted drops); with moderate loss commands
keep being applied, in order, none lost, no trip; every deliberately stale
command (1 s old, command_max_age_ms 30) is refused and the server also
refuses late retransmissions as stale; the blackout trips the watchdog, the
trip clears (by the controller's safety reset) only after the loss stopped,
and commands are applied again; the namespaces are gone afterwards, also
when the soak fails. Skips (77) without root or ip netns.

usage: test_netns_loss.py [--domain N] [--soak PATH]
"""
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import check  # noqa: E402

a = harness.soak_cli(41)

if shutil.which("ip") is None or shutil.which("nft") is None:
    print("SKIP: ip (iproute2) or nft (nftables) is not installed")
    sys.exit(77)
if subprocess.run(["ip", "netns", "list"], capture_output=True).returncode != 0:
    print("SKIP: ip netns is not available here")
    sys.exit(77)


def our_namespaces():
    out = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    return set(re.findall(r"pamhil-(?:srv|ctl)-\d+", out))


before = our_namespaces()
LOSS_START, BLACKOUT, BLACKOUT_END, DURATION = 6.0, 22.0, 24.0, 40.0
s, work = harness.run_soak(a, "pamhil-netns-test-", DURATION, [
    "--netns", "--faults", "none", "--no-lift-lower", "--setpoint-hold", "1", "--watchdog", "0.5",
    "--max-age-ms", "30", "--stale-every", "500", "--report-every", "100", "--cyclictest", "none",
    "--loss", f"{LOSS_START:g}:10,14:30,{BLACKOUT:g}:100!,{BLACKOUT_END:g}:0"],
    skip_on_77="pamhil-soak cannot make network namespaces here")
check(our_namespaces() <= before, f"the namespaces are gone ({sorted(our_namespaces() - before)})")
if s is None:
    harness.finish()
segs = {seg["name"]: seg for seg in s["segments"]}
print("# segments:")
for seg in s["segments"]:
    print(f"#   {seg['name']:26} {seg['from_s']:6.1f}-{seg['to_s']:6.1f} s  sent {seg['commands_sent']:5}  applied "
          f"{seg['commands_applied']:5}  superseded {seg['commands_superseded']:4}  blocked {seg['commands_blocked']:4}  "
          f"late {seg['commands_late']}  lost {seg['commands_lost']}  reordered {seg['commands_reordered']}  "
          f"send->applied {seg['apply_latency_us']}  server rejected {seg['server_rejected']}  trips {seg['trips']}")
print(f"# trips: {[(t['t_s'], t['cause'], t['kind'], t['cleared_s']) for t in s['trips']]}")
print(f"# packets dropped by nft: {s['packets_dropped_by_nft']}; states lost {s['states_lost']} of "
      f"{s['states_received']}")

check(s["packets_dropped_by_nft"] > 1000, f"nftables dropped packets ({s['packets_dropped_by_nft']})")
check(s["commands_reordered"] == 0 and s["commands_applied_twice"] == 0,
      f"no command applied out of order or twice over the whole run ({s['commands_reordered']}, "
      f"{s['commands_applied_twice']})")
check(s["commands_applied"] == s["commands_applied_server"] == s["commands_applied_recording"],
      f"applied commands counted alike: {s['commands_applied']} / server {s['commands_applied_server']} / "
      f"recording {s['commands_applied_recording']}")
real_unexpected = s["unexpected_trips"] - s["unexpected_trips_after_stall"]
check(real_unexpected == 0, f"no unexpected trip ({s['unexpected_trips']}, {s['unexpected_trips_after_stall']} "
      f"after a stall of the machine)")

for name in ("loss 10%", "loss 30%"):
    seg = segs.get(name)
    if not check(seg is not None, f"segment '{name}' ran"):
        continue
    check(seg["commands_applied"] > 0.3 * seg["commands_sent"] and seg["commands_applied"] > 1000,
          f"{name}: commands keep being applied ({seg['commands_applied']} of {seg['commands_sent']})")
    check(seg["commands_lost"] == 0 and seg["commands_reordered"] == 0,
          f"{name}: none lost ({seg['commands_lost']}), none out of order ({seg['commands_reordered']})")
    check(not any(t["kind"] == "unexpected" and max(t["server_stall_ms"], t["controller_stall_ms"]) < 250
                  for t in s["trips"] if seg["from_s"] <= t["t_s"] < seg["to_s"]),
          f"{name}: no watchdog trip")

check(s["commands_stale_sent"] > 0 and s["commands_stale_applied"] == 0
      and s["commands_stale_rejected"] == s["commands_stale_sent"],
      f"deliberately stale commands all refused ({s['commands_stale_rejected']} of {s['commands_stale_sent']}, "
      f"applied {s['commands_stale_applied']})")
stale_server = s["commands_rejected"]["stale"]
# A stale command sent under loss may be dropped and then superseded by a newer
# sample before the reliable writer retransmits it (history depth 1), so it
# never reaches the server. Those sent with no loss must all arrive and be
# counted as stale (the age check comes first in comms, before any trip block).
stale_no_loss = sum(seg["commands_stale_rejected"] for seg in s["segments"]
                    if seg["name"].startswith("loss 0%"))
check(stale_no_loss > 0 and stale_server >= stale_no_loss,
      f"the server counted {stale_server} stale commands: {s['commands_stale_sent']} sent on purpose, "
      f"{stale_no_loss} of them with no loss (all must arrive); the rest dropped under loss, or "
      f"retransmitted too late")

heavy = [t for t in s["trips"] if t["kind"].startswith("expected (loss 100%")]
if check(len(heavy) == 1 and heavy[0]["cause"] == "watchdog",
         f"the blackout tripped the watchdog ({heavy})"):
    t = heavy[0]
    check(BLACKOUT <= t["t_s"] <= BLACKOUT_END, f"... during the blackout (at {t['t_s']} s)")
    check(t["cleared_s"] is not None and t["cleared_s"] >= BLACKOUT_END,
          f"... and cleared only after the loss stopped (at {t['cleared_s']} s, loss off at {BLACKOUT_END} s)")
check(not s["expectations_missed"], f"no expected trip missing ({s['expectations_missed']})")
after = s["segments"][-1]
check(after["name"] == "loss 0%" and after["commands_applied"] > 1000,
      f"after the blackout commands are applied again ({after['commands_applied']})")
blk = segs.get("loss 100% (trip expected)", {})
check(blk.get("commands_applied", 99) <= 2,
      f"nothing sent in the blackout is applied ({blk.get('commands_applied')}; at most one in flight as it began)")
harness.finish()
