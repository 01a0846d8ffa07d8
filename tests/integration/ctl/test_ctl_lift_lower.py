"""test_ctl_lift_lower.py - `pamctl scenario lift-lower --json` against
pamhild (--mode sim: real time; --mode lockstep: pamctl steps it) gives the
headline figures of `pamsim scenario lift-lower --json` within 2 %; in
lockstep two runs print the same figures, bit for bit."""
from ctl_harness import Server, check, parse_args, rel_diff, run_json

args = parse_args()
ref, _ = run_json([args.pamsim, "scenario", "lift-lower", "--json"])
print(f"pamsim: {ref}")
with Server(args, args.pamhild, args.pamctl, mode=args.mode) as srv:
    got, text = srv.scenario("lift-lower")
    print(f"pamctl ({args.mode}): {got}")
    check(set(got) == set(ref), f"the same keys as pamsim: {sorted(ref)}")
    for k, v in ref.items():
        if v is None:
            check(got[k] is None, f"{k}: null in both")
            continue
        d = rel_diff(got[k], v)
        check(got[k] is not None and d <= 0.02,
              f"{k}: pamctl {got[k]} vs pamsim {v} ({100 * d:.3f} % <= 2 %)")
    if args.mode == "lockstep":
        again, text2 = srv.scenario("lift-lower")
        check(text2 == text, f"lockstep: a second run prints the same figures ({text2})")
    sf, _ = srv.ctl_json("safety", "status", "--json")
    print(f"after the run: safety {sf['state']} ({sf['cause']})")
