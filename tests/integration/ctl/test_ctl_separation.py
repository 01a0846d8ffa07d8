"""test_ctl_separation.py - `pamctl scenario separation --json` (issue 4)
against pamhild: the load separated at 3 s of a lift through a
Disturbance. It prints the keys of `pamsim scenario separation-triggered
--json` with figures within 5 % of it; the safety layer trips with cause
load_separation within two periods and engages the damper; the peak arm
velocity after the separation stays within 10 % of an always-on damper's
(`pamsim scenario separation-damped`)."""
from ctl_harness import Server, check, parse_args, rel_diff, run_json

args = parse_args()
offline, _ = run_json([args.pamsim, "scenario", "separation-triggered", "--json"])
damped, _ = run_json([args.pamsim, "scenario", "separation-damped", "--json"])
v_damped = damped["peak_arm_velocity_after_separation_m_s"]
print(f"pamsim separation-triggered: {offline}")
print(f"pamsim separation-damped (always-on): peak {v_damped} m/s")
with Server(args, args.pamhild, args.pamctl, mode=args.mode) as srv:
    rate = srv.ctl_json("status", "--json")[0]["rate_hz"]
    got, text = srv.scenario("separation")
    print(f"pamctl ({args.mode}): {got}")
    check(set(got) == set(offline), f"the keys of pamsim separation-triggered: {sorted(offline)}")
    for k, v in offline.items():
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            check(got[k] is not None and rel_diff(got[k], v) <= 0.05,
                  f"{k}: pamctl {got[k]} vs pamsim {v} (within 5 %)")
        else:
            check(got[k] == v, f"{k}: pamctl {got[k]!r} == pamsim {v!r}")
    check(got["trip_cause"] == "load_separation", f"trip cause {got['trip_cause']}")
    check(got["damper_engaged"] is True, "the damper was engaged after the separation")
    lat = got["detection_latency_ms"]
    check(lat is not None and 0 < lat <= 2 * 1000.0 / rate + 1e-9,
          f"detected {lat} ms after the separation (<= 2 periods at {rate:.0f} Hz)")
    peak = got["peak_arm_velocity_after_separation_m_s"]
    check(peak <= 1.10 * v_damped, f"peak {peak:.3f} m/s <= 1.1 x always-on {v_damped:.3f} m/s")
    sf, _ = srv.ctl_json("safety", "status", "--json")
    check(sf["state"] == "tripped" and sf["cause"] == "load_separation",
          f"safety status after it: {sf['state']} ({sf['cause']})")
    if args.mode == "lockstep":
        again, text2 = srv.scenario("separation")
        check(text2 == text, "lockstep: a second run prints the same figures")
