"""test_ctl_examples.py - the example controllers (pamhil-bangbang with the
on/off valve, pamhil-pid with the proportional valve) reach and hold set
points 0.6 m and 1.0 m against pamhild (--mode sim or lockstep); in
lockstep a second run gives the same figures, and a run far longer in wall
time than the controller's --timeout ends normally (the time-out is per
step, not per run)."""
from ctl_harness import Server, check, fail, parse_args, run_json

args = parse_args()
# bang-bang holds inside its band (default 0.01 m) plus what a late state
# costs an on/off valve (sim on a loaded machine); the PID closer
TOL = {"bangbang": 0.015 if args.mode == "lockstep" else 0.025, "pid": 0.005}
PLANT_FIGURES = ("final_position_m", "final_error_m", "rms_error_last_1s_m",
                 "max_abs_error_last_1s_m", "reach_time_s", "overshoot_m", "states", "run_time_s")


def verdicts(name, sp, got):
    tol = TOL[name]
    return [
        (got["mode"] == args.mode, f"{name}: the server's mode is {got['mode']}"),
        (got["tripped_states"] == 0, f"{name} {sp} m: the safety layer stayed normal"),
        (abs(got["final_error_m"]) <= tol,
         f"{name} {sp} m: final error {got['final_error_m']:+.4f} m (<= {tol})"),
        (got["rms_error_last_1s_m"] <= tol and got["max_abs_error_last_1s_m"] <= tol,
         f"{name} {sp} m: held over the last second (RMS {got['rms_error_last_1s_m']:.4f} m, "
         f"worst {got['max_abs_error_last_1s_m']:.4f} m)"),
        (got["reach_time_s"] is not None and got["reach_time_s"] < 3.0,
         f"{name} {sp} m: within tolerance after {got['reach_time_s']} s"),
        (got["commands_sent"] >= 1000, f"{name}: {got['commands_sent']} commands streamed"),
    ]


with Server(args, args.pamhild, args.pamctl, mode=args.mode) as srv:
    for name, exe in (("bangbang", args.bangbang), ("pid", args.pid)):
        for sp in (0.6, 1.0):
            # a controller runs real time, below the server's RT thread
            cmd = [exe, sp, "--domain", args.domain, "--rig-id", args.rig, "--reset",
                   "--duration", "5", "--json", "--priority", "20"]
            # sim on a loaded machine: if the controller missed many periods
            # (late PlantStates) and then failed, the run says nothing about
            # the control law: run it again
            for attempt in range(1, 4):
                got, text = run_json(cmd, 120)
                print(f"{name} {sp} m ({args.mode}): {text}")
                bad = [m for ok, m in verdicts(name, sp, got) if not ok]
                missed = got["states_missing"] / max(1, got["states"] + got["states_missing"])
                if not bad or missed <= 0.02 or args.mode != "sim":
                    break
                print(f"attempt {attempt}: {100 * missed:.1f} % of the periods missed, again")
            for ok, msg in verdicts(name, sp, got):
                check(ok, msg)
            if args.mode == "lockstep":
                # the plant's figures; commands_sent counts keep-alive copies
                again, _ = run_json(cmd, 120)
                same = [k for k in PLANT_FIGURES if again[k] == got[k]]
                check(len(same) == len(PLANT_FIGURES),
                      f"{name} {sp} m: a lockstep rerun gives the same figures ({same})")
    if args.mode == "lockstep":
        # 60000 steps: seconds of wall time against a 0.5 s time-out
        got, text = run_json([args.pid, "0.8", "--domain", args.domain, "--rig-id", args.rig, "--reset",
                              "--duration", "60", "--timeout", "0.5", "--json"], 300)
        print(f"pid 0.8 m, 60 s of plant time, --timeout 0.5: {text}")
        check(got["steps"] >= 60000 and got["loop_wall_s"] > 0.5,
              f"a lockstep run of {got['loop_wall_s']:.1f} s wall, {got['steps']} steps, "
              f"outlasts the 0.5 s time-out")
