#!/usr/bin/env python3
"""ServerStatus accounts for every ValveCommand: 200000 written by one
writer as fast as it can (KEEP_LAST 1: most are superseded on the way, in
the writer's or the reader's history or within one period of the RT
thread) and at the end sent = applied + superseded + rejected, exactly.
The client writes its commands 1, 2, 3, ... after its first one was seen
applied (a command written before the server's reader discovered the
writer never reaches the server: counted by the client as `unseen`)."""
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from harness import TESTCLIENT, Server, check, client, finish  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 67
COUNT = int(os.environ.get("PAMHIL_FLOOD_COUNT", "200000"))
UNKNOWN_RIG = 4


def status():
    r = subprocess.run([TESTCLIENT, "--domain", str(domain), "status"], capture_output=True, text=True, timeout=30)
    return json.loads(r.stdout)


srv = Server([], domain)
check(srv.wait_ready(), "pamhild started")
r = client(domain, "flood", COUNT, timeout=300)
flood = json.loads(r.stdout)
print(f"# {flood['sent']} ValveCommands written in {flood['seconds']:.2f} s "
      f"({flood['sent'] / max(flood['seconds'], 1e-9):.0f}/s), {flood['unseen']} before the server saw the writer",
      flush=True)
check(flood["acked"], "the flood was acknowledged")
want = flood["sent"] - flood["unseen"]


def counted(st):
    rejected = sum(v for i, v in enumerate(st["rejected"]) if i != UNKNOWN_RIG)
    return st["commands_applied"] + st["commands_superseded"] + rejected, rejected


# the last commands are in the server's rings a moment after the acks: wait until the counters
# add up or stop moving (then they never will)
st, last, t_still = status(), None, time.monotonic()
while time.monotonic() - t_still < 5.0:
    total, _ = counted(st)
    if total == want:
        break
    if total != last:
        last, t_still = total, time.monotonic()
    time.sleep(0.2)
    st = status()
total, rejected = counted(st)
print(f"# server: applied {st['commands_applied']}, superseded {st['commands_superseded']}, rejected {rejected}",
      flush=True)
check(total == want, f"sent {want} = applied {st['commands_applied']} + superseded {st['commands_superseded']} + "
      f"rejected {rejected} ({total})")
check(st["commands_applied"] > 0 and st["commands_superseded"] > 0, "both applied and superseded commands")
rc = srv.stop()
check(rc == 0, f"pamhild exit status {rc}")
summary = srv.text().strip().splitlines()[-1]
check(f"{st['commands_applied']} commands applied, {st['commands_superseded']} superseded" in summary,
      f"the exit summary says the same: {summary}")
finish()
