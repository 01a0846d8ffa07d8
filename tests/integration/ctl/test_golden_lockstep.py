"""test_golden_lockstep.py - the demo's controllers in lockstep give the
exact state sequence of a recorded reference: pamctl scenario lift-lower and
pamhil-pid (set point 0.8 m, 3 s) against pamhild --mode lockstep --record,
the recording (every number %.17g: exact doubles) compared with the
reference in golden/ column by column, bit for bit, except the wall-clock
t_mono_ns and the controllers' command numbering (last_*_seq: how many
keep-alive copies a controller sends depends on its timing, not on the plant).

The reference is a digest of the whole sequence and every 50th row in full
(so a failure names the first row and column that differ). It was recorded
by the server before the redesign of issue 10; record it again only for a
deliberate change of behaviour:
    python3 test_golden_lockstep.py ... --record-golden
"""
import csv
import hashlib
import json
import os
import sys
import tempfile

from ctl_harness import Server, check, fail, parse_args, run, run_json

HERE = os.path.dirname(os.path.abspath(__file__))
GOLDEN = os.path.join(HERE, "golden", "lockstep-demo.json")
IGNORED = {"t_mono_ns", "last_valve_seq", "last_operator_seq"}
EVERY = 50

record_golden = "--record-golden" in sys.argv
if record_golden:
    sys.argv.remove("--record-golden")
args = parse_args()
if args.mode != "lockstep":
    fail("this test runs in lockstep only")


def canonical_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    keep = [i for i, name in enumerate(header) if name not in IGNORED]
    return [header[i] for i in keep], [[r[i] for i in keep] for r in body]


def digest(header, rows):
    h = hashlib.sha256()
    h.update((",".join(header) + "\n").encode())
    for r in rows:
        h.update((",".join(r) + "\n").encode())
    return h.hexdigest()


def one_run(program):
    rec = tempfile.NamedTemporaryFile(prefix="pamhil-golden-", suffix=".csv", delete=False).name
    with Server(args, args.pamhild, args.pamctl, mode="lockstep", extra=["--record", rec]) as srv:
        if program == "lift-lower":
            got, text = srv.scenario("lift-lower")
        else:
            got, text = run_json([args.pid, "0.8", "--domain", args.domain, "--rig-id", args.rig,
                                  "--reset", "--duration", "3", "--json"], 120)
        print(f"{program}: {text}", flush=True)
    header, rows = canonical_rows(rec)
    os.unlink(rec)
    return header, rows


runs = {}
for program in ("lift-lower", "pid"):
    header, rows = one_run(program)
    check(len(rows) > 1000, f"{program}: {len(rows)} periods recorded")
    runs[program] = {"header": header, "periods": len(rows), "sha256": digest(header, rows),
                     "sample_every": EVERY, "samples": rows[::EVERY], "_rows": rows}

if record_golden:
    os.makedirs(os.path.dirname(GOLDEN), exist_ok=True)
    out = {k: {kk: vv for kk, vv in v.items() if kk != "_rows"} for k, v in runs.items()}
    with open(GOLDEN, "w") as f:
        json.dump(out, f, indent=0)
        f.write("\n")
    print(f"recorded {GOLDEN}")
    sys.exit(0)

with open(GOLDEN) as f:
    golden = json.load(f)
for program, got in runs.items():
    ref = golden[program]
    check(got["header"] == ref["header"], f"{program}: the recording's columns are the reference's")
    if got["sha256"] == ref["sha256"] and got["periods"] == ref["periods"]:
        check(True, f"{program}: {got['periods']} periods, bit-identical to the reference "
                    f"(sha256 {got['sha256'][:16]})")
        continue
    # name the first sampled row and column that differ
    for k, (a, b) in enumerate(zip(got["_rows"][::EVERY], ref["samples"])):
        if a != b:
            cols = [f"{ref['header'][i]}: {b[i]} -> {a[i]}" for i in range(len(a)) if a[i] != b[i]]
            fail(f"{program}: row {k * EVERY} differs from the reference: " + "; ".join(cols[:6]))
    fail(f"{program}: {got['periods']} periods (reference {ref['periods']}), sha256 "
         f"{got['sha256'][:16]} (reference {ref['sha256'][:16]}): differs between the sampled rows")
