#!/usr/bin/env python3
"""test_safety_replay.py REPLAY EXCERPT - pamhil-safety-replay on the recorded
false trip (docs/realtime.md, "The false separation trip").

EXCERPT is 180 periods of a stressed soak's recording (pamhild 1 kHz, sim),
from the arm's last 113 ms of lowering to 17 ms after the false trip: a 4 mm
position bias left on by a fault script that a watchdog trip cut short, the
arm landing on the lower stop (in the step of period 64263) and resting
there while the valve exhausts; the recording trips load_separation at
period 64313 (the balance read 18.9 kg against a 29.0 kg baseline). Today's libpamsafety must
not trip on those states, and the replay must say that it differs from the
recording exactly there. A cut of the excerpt before the trip must replay
identically (exit 0)."""
import os
import re
import subprocess
import sys
import tempfile

FALSE_TRIP_PERIOD = 64313
LANDING_PERIOD = 64263


def run(replay, *args):
    r = subprocess.run([replay, *args], capture_output=True, text=True, timeout=60)
    return r.returncode, r.stdout, r.stderr


def check(cond, what):
    if not cond:
        print("FAIL: " + what)
        sys.exit(1)
    print("ok: " + what)


def main():
    replay, excerpt = sys.argv[1], sys.argv[2]

    rc, out, err = run(replay, excerpt)
    print(out + err)
    check(rc == 1, f"the replay differs from the recording (exit {rc})")
    check(re.search(r"180 rows at 1000 Hz, 0 trips replayed, 1 recorded", out) is not None,
          "no trip replayed, the recorded one listed")
    check(f"recorded trip: period {FALSE_TRIP_PERIOD} " in out and "cause load_separation" in out,
          f"the recorded trip is load_separation at period {FALSE_TRIP_PERIOD}")
    differs = [int(p) for p in re.findall(r"^differs: period (\d+)", out, re.M)]
    check(differs and differs[0] == FALSE_TRIP_PERIOD and
          all("replay normal/none, recording tripped/load_separation" in line
              for line in out.splitlines() if line.startswith("differs")),
          "the first period that differs is the false trip's, and the replay stays normal")

    # period k's monitors see the state at the end of period k - 1
    rc, out, _ = run(replay, "--trace", f"{LANDING_PERIOD}:{LANDING_PERIOD + 3}", excerpt)
    lines = [line for line in out.splitlines() if line.startswith("  ")]
    check(len(lines) == 4, "--trace prints the periods asked for")
    check("(invalid)" not in lines[0] and all("(invalid)" in line for line in lines[1:]),
          "the load estimate is used in flight, not at rest on the stop (seen 4 mm up)")

    with tempfile.TemporaryDirectory() as d:
        cut = os.path.join(d, "before-trip.csv")
        with open(excerpt) as src, open(cut, "w") as dst:
            for i, line in enumerate(src):
                if i > 100:
                    break
                dst.write(line)
        rc, out, _ = run(replay, cut)
        check(rc == 0 and "0 periods differ" in out, "the excerpt before the trip replays identically")

    rc, _, err = run(replay, "--trace", "9:1", excerpt)
    check(rc == 2 and "--trace 9:1" in err, "a bad --trace is refused with its bound (exit 2)")
    rc, _, err = run(replay, "--set", "separation_drop_kg=0", excerpt)
    check(rc == 1 and "separation_drop_kg" in err, "a bad --set names the key")
    rc, _, err = run(replay, os.path.join(tempfile.gettempdir(), "no-such-recording.csv"))
    check(rc == 1 and "no-such-recording.csv" in err, "a missing file is named")
    return 0


if __name__ == "__main__":
    sys.exit(main())
