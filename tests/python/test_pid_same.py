"""test_pid_same.py DOMAIN_BASE - the Python PID (examples/python/pid.py)
against the C PID (examples/pamhil-pid) with the same gains, each in the
same pamhil-test case (lockstep at 1 kHz, one command a period, each on a
pamhild of its own): the recordings agree row for row, arm_position_m to
1e-9 m (they are expected equal to the bit). The case is written here: a
reference that holds, ramps and oscillates with its velocity feed-forward,
an operator force and a load change, so that every branch of the law and
of the reference handling is driven. The Python PID runs twice, in its
default loop (Client.run_lockstep) and with --loop step (Client.step_with). The example
case examples/cases/python-pid-step.yaml runs beside them and must pass.

usage: /usr/bin/python3 tests/python/test_pid_same.py DOMAIN_BASE   (meson test python_pid_same;
       pamhil-test -j 2 takes DOMAIN_BASE and DOMAIN_BASE + 1)
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "integration"))
import harness  # noqa: E402
from harness import check, finish  # noqa: E402

BASE = int(sys.argv[1]) if len(sys.argv) > 1 else 112
PAMHIL_TEST = os.path.join(harness.BUILD, "server", "pamhil-test", "pamhil-test")
EXAMPLE_CASE = os.path.join(harness.SOURCE, "examples", "cases", "python-pid-step.yaml")
TOL_M = 1e-9

CASE = """suite: same
name: {name}
duration: 5
server: {{mode: lockstep, rate: 1000, plant: {{m: 30}}}}
controller:
  command: "{command} 0.5 --kp 18 --ki 5 --kd 1.2 --rig-id {{rig_id}} --domain {{domain}} --rate {{rate}} --duration {{duration}}{extra}"
reference:
  - {{at: 0, hold: 0.5}}
  - {{at: 1.0, ramp: {{to: 0.9, duration: 0.8}}}}
  - {{at: 2.5, sine: {{offset: 0.7, amplitude: 0.1, frequency: 1.0}}}}
reference_velocity: true
operator_force:
  - {{at: 3.5, hold: 25}}
faults:
  - {{at: 4.0, kind: load, value: 45}}
expect:
  - no_trip: {{}}
  - no_rejected: {{}}
"""
CONTROLLERS = {
    "c": ("{examples}/pamhil-pid", ""),
    "python": ("/usr/bin/python3 {examples}/python/pid.py", ""),
    "python-step": ("/usr/bin/python3 {examples}/python/pid.py", " --loop step"),
}


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    tmp = tempfile.mkdtemp(prefix="pamhil-python-same-")
    files = []
    for name, (command, extra) in CONTROLLERS.items():
        path = os.path.join(tmp, f"same-{name}.yaml")
        with open(path, "w") as f:
            f.write(CASE.format(name=name, command=command, extra=extra))
        files.append(path)
    out, js = os.path.join(tmp, "out"), os.path.join(tmp, "report.json")
    cmd = [PAMHIL_TEST, "run", "-j", "2", "--domain-base", str(BASE), "--out", out, "--json", js] + files + \
        [EXAMPLE_CASE]
    # pamhil-test itself gives its controllers the build tree's package and library
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PAMHIL_CLIENT_LIBRARY", "LD_LIBRARY_PATH")}
    print("+ " + " ".join(cmd) + "   (no PYTHONPATH, PAMHIL_CLIENT_LIBRARY, LD_LIBRARY_PATH)", flush=True)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=1800, env=env)
    print(p.stdout, flush=True)
    check(p.returncode == 0, f"pamhil-test: every case passes (exit {p.returncode})")
    if not os.path.exists(js):
        return
    rep = json.load(open(js))
    cases = {c["name"]: c for c in rep["cases"]}
    for c in rep["cases"]:
        check(c["status"] == "pass", f"{c['suite']}/{c['name']}: {c['status']} {c.get('error') or ''}")
        if c["status"] != "pass":
            log = (c.get("artifacts") or {}).get("controller_log")
            if log and os.path.exists(log):
                print(f"---- {c['name']} controller.log ----\n" + open(log, errors="replace").read())
    check("pid-step-0.8" in cases, "examples/cases/python-pid-step.yaml ran")
    if not all(n in cases for n in CONTROLLERS):
        return
    rec = {n: rows(cases[n]["artifacts"]["recording"]) for n in CONTROLLERS}
    ref = rec["c"]
    check(len(ref) >= 5000, f"the C PID's recording: {len(ref)} rows")
    for name in ("python", "python-step"):
        mine = rec[name]
        check(len(mine) == len(ref), f"{name}: {len(mine)} rows, the C PID's {len(ref)}")
        n = min(len(mine), len(ref))
        worst_x = max((abs(float(a["arm_position_m"]) - float(b["arm_position_m"])) for a, b in zip(ref, mine)),
                      default=float("nan"))
        worst_u = max((abs(float(a["valve_u"]) - float(b["valve_u"])) for a, b in zip(ref, mine)),
                      default=float("nan"))
        same_t = all(a["t_s"] == b["t_s"] for a, b in zip(ref[:n], mine[:n]))
        first = next((i for i, (a, b) in enumerate(zip(ref, mine))
                      if abs(float(a["arm_position_m"]) - float(b["arm_position_m"])) > TOL_M), None)
        check(same_t, f"{name}: the same plant times row for row")
        check(worst_x <= TOL_M, f"{name}: arm_position_m within {TOL_M:g} m of the C PID's on every row "
              f"(worst {worst_x:.3g} m, valve_u worst {worst_u:.3g})" +
              (f"; first beyond at t = {ref[first]['t_s']} s" if first is not None else ""))
        bits = sum(a["arm_position_m"] != b["arm_position_m"] for a, b in zip(ref, mine))
        print(f"      {name}: {bits} of {n} rows differ in their printed %.17g value", flush=True)
    follows = [float(r["arm_position_m"]) for r in ref if 2.0 <= float(r["t_s"]) <= 2.4]
    check(follows and max(follows) > 0.8, "the case drives the ramp: the arm is above 0.8 m at t in [2, 2.4] s")


main()
finish()
