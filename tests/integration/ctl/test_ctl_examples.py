"""test_ctl_examples.py - the example controllers (pamhil-bangbang with the
on/off valve, pamhil-pid with the proportional valve) reach and hold set
points 0.6 m and 1.0 m against pamhild (--mode sim or lockstep); in
lockstep a second run prints the same summary."""
from ctl_harness import check, parse_args, run_json, Server

args = parse_args()
# bang-bang holds inside its band (default 0.01 m); the PID closer
TOL = {"bangbang": 0.015, "pid": 0.005}
PLANT_FIGURES = ("final_position_m", "final_error_m", "rms_error_last_1s_m",
                 "max_abs_error_last_1s_m", "reach_time_s", "overshoot_m", "states", "run_time_s")
with Server(args, args.pamhild, args.pamctl, mode=args.mode) as srv:
    for name, exe in (("bangbang", args.bangbang), ("pid", args.pid)):
        for sp in (0.6, 1.0):
            cmd = [exe, sp, "--domain", args.domain, "--reset", "--duration", "5", "--json"]
            got, text = run_json(cmd, 120)
            print(f"{name} {sp} m ({args.mode}): {text}")
            check(got["mode"] == args.mode, f"{name}: the server's mode is {got['mode']}")
            check(got["tripped_states"] == 0, f"{name} {sp} m: the safety layer stayed normal")
            check(abs(got["final_error_m"]) <= TOL[name],
                  f"{name} {sp} m: final error {got['final_error_m']:+.4f} m (<= {TOL[name]})")
            check(got["rms_error_last_1s_m"] <= TOL[name] and got["max_abs_error_last_1s_m"] <= TOL[name],
                  f"{name} {sp} m: held over the last second (RMS {got['rms_error_last_1s_m']:.4f} m, "
                  f"worst {got['max_abs_error_last_1s_m']:.4f} m)")
            check(got["reach_time_s"] is not None and got["reach_time_s"] < 3.0,
                  f"{name} {sp} m: within tolerance after {got['reach_time_s']} s")
            check(got["commands_sent"] >= 1000, f"{name}: {got['commands_sent']} commands streamed")
            if args.mode == "lockstep":
                # the plant's figures; commands_sent counts keep-alive copies
                again, _ = run_json(cmd, 120)
                same = [k for k in PLANT_FIGURES if again[k] == got[k]]
                check(len(same) == len(PLANT_FIGURES),
                      f"{name} {sp} m: a lockstep rerun gives the same figures ({same})")
