#!/usr/bin/env python3
"""Every start-up failure of pamhild ends the process with one line on
stderr naming the cause and a non-zero exit status (2: a configuration
value refused, 1: what the machine refuses), never a hang; a stop signal
ends it in every phase of start-up (exit 0, one line naming the phase).

Times are measured and printed, and only bounded generously (HANG_S): the
machine may be loaded, and what is judged is that the process ends by
itself rather than how fast. Cases that cannot be set up here (no setpriv,
a user that cannot run the build tree) are skipped with the reason."""
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from harness import BUILD, PAMHILD, Server, check, finish  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 65
HANG_S = 10.0  # a process still there after this has hung
HOOK = os.path.join(BUILD, "tests", "integration", "libpamhil_startup_hook.so")
tmp = tempfile.mkdtemp(prefix="pamhil-startup-")
table = []  # (case, exit status, seconds, line) for the summary at the end
# rig mode runs open here only with [dds] insecure = true, which says so on a line of its own
INSECURE_WARNING = "WARNING: rig mode WITHOUT DDS Security"
RIG_OPEN = ["--mode", "rig", "--set", "dds.insecure=true"]


def no_rtprio():
    # an RLIMIT_RTPRIO would let an unprivileged process have SCHED_FIFO
    resource.setrlimit(resource.RLIMIT_RTPRIO, (0, 0))


def run(case, args, prefix=None, env=None, preexec=None):
    """pamhild with args until it ends by itself (or HANG_S); returns (rc, lines, seconds)."""
    cmd = (prefix or []) + [PAMHILD, "--domain", str(domain)] + args
    e = dict(os.environ)
    e.update(env or {})
    print("+ " + " ".join(cmd), flush=True)
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=e,
                         preexec_fn=preexec)
    try:
        out, err = p.communicate(timeout=HANG_S)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        check(False, f"{case}: still running after {HANG_S:g} s (killed)")
        return None, err.splitlines(), HANG_S
    dt = time.monotonic() - t0
    lines = [ln for ln in err.splitlines() if ln.strip() and INSECURE_WARNING not in ln]
    table.append((case, p.returncode, dt, lines[0] if lines else ""))
    return p.returncode, lines, dt


def failure(case, args, want_rc, want_text, **kw):
    """One start-up failure: exit status, exactly one line containing want_text, ended by itself."""
    rc, lines, dt = run(case, args, **kw)
    if rc is None:
        return
    check(rc == want_rc, f"{case}: exit status {rc} == {want_rc} ({dt:.3f} s)")
    check(len(lines) == 1 and want_text in lines[0],
          f"{case}: one line naming the cause ({want_text!r}): {lines}")
    check(dt < HANG_S, f"{case}: ended by itself in {dt:.3f} s")


def cap_eff_has_sys_nice():
    with open("/proc/self/status") as f:
        for ln in f:
            if ln.startswith("CapEff:"):
                return bool(int(ln.split()[1], 16) & (1 << 23))
    return False


RT_REFUSED = "and --require-rt given: giving up"

# ---- --require-rt without the right to SCHED_FIFO
ran_rt_case = False
setpriv = shutil.which("setpriv")
if os.geteuid() == 0 and setpriv:
    nobody = [setpriv, "--reuid=65534", "--regid=65534", "--clear-groups", "--inh-caps=-all"]
    probe = subprocess.run(nobody + ["test", "-x", PAMHILD], capture_output=True)
    if probe.returncode == 0:
        failure("--require-rt as user nobody", ["--require-rt"], 1, RT_REFUSED, prefix=nobody, preexec=no_rtprio)
        ran_rt_case = True
    else:
        print(f"SKIP (one case): user nobody cannot run {PAMHILD} here")
    no_nice = [setpriv, "--inh-caps=-sys_nice", "--bounding-set=-sys_nice"]
    probe = subprocess.run(no_nice + ["true"], capture_output=True)
    if probe.returncode == 0:
        failure("--require-rt as root without CAP_SYS_NICE", ["--require-rt"], 1, RT_REFUSED, prefix=no_nice,
                preexec=no_rtprio)
        ran_rt_case = True
    else:
        print(f"SKIP (one case): setpriv cannot drop CAP_SYS_NICE here: {probe.stderr.decode().strip()}")
elif os.geteuid() != 0 and not cap_eff_has_sys_nice():
    failure("--require-rt as an unprivileged user", ["--require-rt"], 1, RT_REFUSED, preexec=no_rtprio)
    ran_rt_case = True
if not ran_rt_case:
    print("SKIP (--require-rt cases): neither an unprivileged user nor a root without CAP_SYS_NICE "
          "(setpriv) is available here")

# ---- a CAN interface that does not exist (or no PF_CAN at all in this kernel)
failure("--mode rig --can nosuchcan0 (insecure)", RIG_OPEN + ["--can", "nosuchcan0"], 1, "nosuchcan0")
# ---- rig mode without DDS Security and without insecure = true: before the CAN bus
failure("--mode rig --can nosuchcan0 (no security)", ["--mode", "rig", "--can", "nosuchcan0"], 2,
        "mode rig refuses to run without DDS Security")

# ---- a recording that cannot be written
failure("--record /nonexistent/dir/x.csv", ["--record", "/nonexistent/dir/x.csv"], 1,
        "record /nonexistent/dir/x.csv: No such file or directory")

# ---- DDS: a domain our config refuses, and what Cyclone refuses
failure("--domain 300", ["--domain", "300"], 2, "[dds] domain = 300: must be an integer in [0, 232]")
bad_xml = os.path.join(tmp, "malformed.xml")
with open(bad_xml, "w") as f:
    f.write("<CycloneDDS><Domain><General>\n")
failure("CYCLONEDDS_URI malformed XML", [], 1, "DDS set-up failed on domain", env={"CYCLONEDDS_URI": "file://" + bad_xml})
failure("CYCLONEDDS_URI a file that does not exist", [], 1, "can't open configuration file",
        env={"CYCLONEDDS_URI": "file://" + os.path.join(tmp, "nonexistent.xml")})
no_if = os.path.join(tmp, "nosuchif.xml")
with open(no_if, "w") as f:
    f.write('<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General><Interfaces>'
            '<NetworkInterface name="nosuchif0"/></Interfaces></General></Domain></CycloneDDS>')
failure("CYCLONEDDS_URI an interface that does not exist", [], 1, "nosuchif0",
        env={"CYCLONEDDS_URI": "file://" + no_if})
# a fixed participant index already taken on this domain: Cyclone cannot bind its ports
loop_xml = os.environ["CYCLONEDDS_URI"][len("file://"):]
idx0 = os.path.join(tmp, "index0.xml")
with open(loop_xml) as f, open(idx0, "w") as g:
    g.write(f.read().replace("<ParticipantIndex>auto</ParticipantIndex>", "<ParticipantIndex>0</ParticipantIndex>"))
first = Server([], domain, env={"CYCLONEDDS_URI": "file://" + idx0})
if check(first.wait_ready(), "a server with participant index 0 starts"):
    failure("DDS participant index taken (a second server)", ["--rig-id", "2"], 1, "failed to create unicast sockets",
            env={"CYCLONEDDS_URI": "file://" + idx0})
check(first.stop() == 0, "the first server of that domain stops cleanly")

# ---- configuration values refused
failure("--rate 20000", ["--rate", "20000"], 2, "rate_hz = 20000: must be a number in [100, 10000] Hz")
failure("--set plant.m=-1", ["--set", "plant.m=-1"], 2, "[plant] m = -1 kg: must be in [0, 10000] kg")
failure("--set server.nosuch=1", ["--set", "server.nosuch=1"], 2, "nosuch")
bad_cpu = min(os.cpu_count() + 3, 1023)
failure(f"--cpu {bad_cpu}", ["--cpu", str(bad_cpu)], 2, "this machine has cores")
ini = os.path.join(tmp, "bad.ini")
with open(ini, "w") as f:
    f.write("[server]\nrate_hz = 1000\n[safety]\nwatchdog_timeout_s = -1\n")
failure("config file: watchdog_timeout_s = -1", ["--config", ini], 2, "bad.ini:4")
failure("--config a file that does not exist", ["--config", os.path.join(tmp, "nonexistent.ini")], 2, "nonexistent.ini")
failure("--seed -1", ["--seed", "-1"], 2, "[server] seed = '-1': must be an integer in [0, 2^63)")
failure("--set server.initial_x_m=0.5", ["--set", "server.initial_x_m=0.5"], 2,
        "[server] initial_x_m = 0.5: must be in [0, 0.35] m")

# ---- a stimulus file refused: one line FILE:LINE:COLUMN naming the field and its bound
for name, text, want in [
        ("a reference out of bounds", "t_s,reference_position_m\n0,0.5\n1,2.5\n",
         ":3:3: reference_position_m = 2.5: must be in [0, 2] m"),
        ("t_s going back", "t_s,operator_force_N\n0,1\n2,1\n1,1\n",
         ":4:1: t_s = 1: before the previous row's 2"),
        ("a field that is not a number", "t_s,reference_position_m,reference_velocity_m_s\n0,0.5,x\n",
         ":2:7: reference_velocity_m_s = 'x': not a finite number"),
        ("an unknown column", "t_s,reference\n0,0.5\n", ":1:5: column 'reference' is unknown"),
        ("a force above operator_force_max_N", "t_s,operator_force_N\n0,250\n",
         ":2:3: operator_force_N = 250: |Q| must be <= 200 N")]:
    stim = os.path.join(tmp, "stimulus.csv")
    with open(stim, "w") as f:
        f.write(text)
    failure(f"--stimulus: {name}", ["--stimulus", stim], 2, stim + want)
failure("--stimulus a file that does not exist", ["--stimulus", os.path.join(tmp, "nonexistent.csv")], 2,
        "stimulus " + os.path.join(tmp, "nonexistent.csv") + ": No such file or directory")

# ---- a stop signal in every phase of start-up
# (a) right after the spawn, at several delays: whatever phase it hits
phases_hit = {}
for rep in range(2):
    for delay_ms in (0, 5, 20, 30, 40, 50, 60, 75, 90, 110, 140, 200):
        case = f"SIGTERM {delay_ms} ms after spawn (#{rep + 1})"
        p = subprocess.Popen([PAMHILD, "--domain", str(domain)], stderr=subprocess.PIPE, text=True)
        time.sleep(delay_ms / 1000.0)
        t0 = time.monotonic()
        p.send_signal(signal.SIGTERM)
        try:
            _, err = p.communicate(timeout=HANG_S)
        except subprocess.TimeoutExpired:
            p.kill()
            p.communicate()
            check(False, f"{case}: still running {HANG_S:g} s after the signal")
            continue
        dt = time.monotonic() - t0
        lines = [ln for ln in err.splitlines() if ln.strip()]
        phase = "before main"  # killed by the default action before main blocked the signal
        for ln in lines:
            if "during start-up (" in ln:
                phase = ln.split("during start-up (")[1].split(")")[0]
            elif "SIGTERM: stopping" in ln:
                phase = "running"
        phases_hit[phase] = phases_hit.get(phase, 0) + 1
        ok = p.returncode == 0 or (p.returncode == -signal.SIGTERM and phase == "before main")
        check(ok, f"{case}: exit status {p.returncode} in phase {phase!r}, ended {dt:.3f} s after the signal")
        table.append((case, p.returncode, dt, phase))
print("# phases the signal hit: " + ", ".join(f"{k} {v}" for k, v in sorted(phases_hit.items())), flush=True)

# (b) each phase held by the hook: the signal comes in exactly that phase
PHASES = ["RT check", "memory lock", "stimulus", "plant", "rings", "DDS set-up", "recording", "publisher", "RT thread"]


def held(case, phase, hold_s, args, signals, want_rc, want_text):
    env = dict(os.environ, LD_PRELOAD=HOOK, PAMHIL_TEST_HOLD_PHASE=phase, PAMHIL_TEST_HOLD_S=str(hold_s))
    log = open(os.path.join(tmp, "held.log"), "w+")
    p = subprocess.Popen([PAMHILD, "--domain", str(domain)] + args, stderr=log, env=env)
    t_wait = time.monotonic()
    while time.monotonic() - t_wait < HANG_S and p.poll() is None:
        log.seek(0)
        if "startup_hook: holding phase" in log.read():
            break
        time.sleep(0.01)
    else:
        check(False, f"{case}: the hook never held phase {phase!r}")
        p.kill()
        p.wait()
        return
    t0 = time.monotonic()
    for sig in signals:
        p.send_signal(sig)
        time.sleep(0.05)  # the second after the first, as a user would
    try:
        rc = p.wait(HANG_S)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait()
        check(False, f"{case}: still running {HANG_S:g} s after the signal")
        return
    dt = time.monotonic() - t0
    log.seek(0)
    lines = [ln for ln in log.read().splitlines()
             if ln.strip() and not ln.startswith("startup_hook:") and INSECURE_WARNING not in ln]
    table.append((case, rc, dt, lines[0] if lines else ""))
    check(rc == want_rc, f"{case}: exit status {rc} == {want_rc}, {dt:.3f} s after the signal")
    check(len(lines) == 1 and want_text in lines[0], f"{case}: one line {want_text!r}: {lines}")


for phase in PHASES:
    held(f"SIGTERM while {phase} is held 1 s", phase, 1.0, [], [signal.SIGTERM], 0,
         f"SIGTERM during start-up ({phase}): stopping")
# the rig master's phase (the hold comes before the CAN socket: no CAN needed to stop there)
held("SIGTERM while rig master is held 1 s", "rig master", 1.0, RIG_OPEN + ["--can", "nosuchcan0"],
     [signal.SIGTERM], 0, "SIGTERM during start-up (rig master): stopping")
held("SIGINT while DDS set-up is held 1 s", "DDS set-up", 1.0, [], [signal.SIGINT], 0,
     "SIGINT during start-up (DDS set-up): stopping")
# (c) a phase that never ends: the stop guard ends the process after its grace
held("SIGTERM while DDS set-up never ends", "DDS set-up", 60.0, [], [signal.SIGTERM], 1,
     "SIGTERM 3 s ago and still in DDS set-up: exiting without a clean stop")
# (d) a second signal ends it at once
held("SIGTERM, then SIGINT, while DDS set-up never ends", "DDS set-up", 60.0, [], [signal.SIGTERM, signal.SIGINT], 1,
     "again while stopping (DDS set-up): exiting at once")

print("\n# case | exit status | seconds to exit | line", flush=True)
for case, rc, dt, line in table:
    print(f"# {case} | {rc} | {dt:.3f} | {line}", flush=True)
finish()
