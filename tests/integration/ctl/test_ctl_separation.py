"""test_ctl_separation.py - `pamctl scenario separation --json` (issue 4):
the load separated at 3 s of a lift through a Disturbance; the safety
layer trips with cause load_separation within two periods, engages the
damper, and the peak arm velocity after the separation stays within 10 %
of what an always-on damper gives (`pamsim scenario separation-damped`)."""
from ctl_harness import Server, check, parse_args, run_json

args = parse_args()
free, _ = run_json([args.pamsim, "scenario", "separation", "--json"])
damped, _ = run_json([args.pamsim, "scenario", "separation-damped", "--json"])
v_free = free["peak_arm_velocity_after_separation_m_s"]
v_damped = damped["peak_arm_velocity_after_separation_m_s"]
print(f"pamsim: peak after separation {v_free} m/s undamped, {v_damped} m/s always-on damper")
KEYS = {"peak_arm_velocity_after_separation_m_s", "trip_cause", "detection_latency_ms",
        "damper_engaged"}
with Server(args, args.pamhild, args.pamctl, mode=args.mode) as srv:
    rate = srv.ctl_json("status", "--json")[0]["rate_hz"]
    got, text = srv.ctl_json("scenario", "separation", "--json", timeout=180)
    print(f"pamctl ({args.mode}): {got}")
    check(set(got) == KEYS, f"keys {sorted(KEYS)}")
    check(got["trip_cause"] == "load_separation", f"trip cause {got['trip_cause']}")
    check(got["damper_engaged"] is True, "the damper was engaged after the separation")
    lat = got["detection_latency_ms"]
    check(lat is not None and 0 < lat <= 2 * 1000.0 / rate + 1e-9,
          f"detected {lat} ms after the separation (<= 2 periods at {rate:.0f} Hz)")
    peak = got["peak_arm_velocity_after_separation_m_s"]
    check(peak <= 1.10 * v_damped,
          f"peak {peak:.3f} m/s <= 1.1 x always-on {v_damped:.3f} m/s (undamped {v_free:.3f})")
    sf, _ = srv.ctl_json("safety", "status", "--json")
    check(sf["state"] == "tripped" and sf["cause"] == "load_separation",
          f"safety status after it: {sf['state']} ({sf['cause']})")
    if args.mode == "lockstep":
        again, text2 = srv.ctl_json("scenario", "separation", "--json", timeout=180)
        check(text2 == text, "lockstep: a second run prints the same figures")
