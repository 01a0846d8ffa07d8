#!/usr/bin/env python3
"""Read meson's testlog.json and print one line 'N passed, N failed'
(skipped tests are listed apart); exit 1 if anything failed."""
import json
import sys

passed = failed = skipped = 0
failures = []
with open(sys.argv[1]) as log:
    for line in log:
        if not line.strip():
            continue
        t = json.loads(line)
        r = t.get("result")
        if r in ("OK", "EXPECTEDFAIL"):
            passed += 1
        elif r == "SKIP":
            skipped += 1
        else:
            failed += 1
            failures.append(f'{t.get("name")} ({r})')
for f in failures:
    print(f"FAILED: {f}")
if skipped:
    print(f"({skipped} skipped)")
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
