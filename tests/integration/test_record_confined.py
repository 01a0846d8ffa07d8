#!/usr/bin/env python3
"""ServerCommand RECORD_START writes only inside [log] record_dir (issue 13).

pamhild with [log] record_dir = REC and its operator's own --record OPREC:
1. While --record runs: RECORD_START /etc/pamhil-confined-PID.csv,
   ../x.csv, an empty name and a valid fresh.csv are each refused
   (`pamctl record-server start` exits 1 with pamhild's reason), counted in
   rejected[server_command] and answered in ServerStatus (command_seq,
   command_status = -server_command - 1, command_reason); the --record file
   keeps growing after the refusals; RECORD_STOP then ends it, logged, with
   every period from the first on kept.
2. With nothing recording: a symbolic link in REC pointing outside (its
   target is never created) and an existing file (its bytes unchanged) are
   refused and counted the same way.
3. A valid name: good.csv created in REC with mode 0640, readable; a
   second RECORD_START while it runs is refused; after RECORD_STOP it holds
   every period while it ran, without a gap.
4. Nothing created or changed outside REC: the listings and mtimes of the
   directories around it before and after; /etc/pamhil-confined-PID.csv
   and ../x.csv (from the server's working directory) do not exist.
5. Without a record_dir: RECORD_START refused with "set [log] record_dir",
   counted, nothing created. A record_dir that is a file or missing:
   pamhild exits 1 with one line naming [log] record_dir."""
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from harness import PAMCTL, PAMHILD, Server, check, finish, read_csv, run  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 205
REFUSED = -12 - 1  # -REJECT_SERVER_COMMAND - 1

root = tempfile.mkdtemp(prefix="pamhil-confined-")
work = os.path.join(root, "work")       # the server's working directory
rec = os.path.join(root, "rec")         # [log] record_dir
outside = os.path.join(root, "outside")  # where the symbolic link points
for d in (work, rec, outside):
    os.mkdir(d)
oprec = os.path.join(root, "oprec.csv")  # the operator's --record
existing = os.path.join(rec, "existing.csv")
EXISTING_BYTES = b"period,keep\n1,these bytes\n"
with open(existing, "wb") as f:
    f.write(EXISTING_BYTES)
os.utime(existing, (1000000000, 1000000000))
link = os.path.join(rec, "link.csv")
escape = os.path.join(outside, "escape.csv")
os.symlink(escape, link)
etc_name = f"/etc/pamhil-confined-{os.getpid()}.csv"
os.chdir(work)


def pamctl(*words, timeout=120):
    return run([PAMCTL, "--domain", str(domain), "--timeout", "20"] + [str(w) for w in words], timeout,
               check_rc=False)


def status():
    p = pamctl("status", "--json")
    return json.loads(p.stdout) if p.returncode == 0 else {}


def snapshot():
    """name -> (lstat mtime, size) of every entry around the record directory"""
    out = {}
    for d in (root, work, rec, outside):
        for n in os.listdir(d):
            st = os.lstat(os.path.join(d, n))
            out[os.path.join(d, n)] = (st.st_mtime_ns, st.st_size)
    return out


def wait_for(cond, what, timeout=60):
    """poll cond() until true (a condition, never a deadline asserted: the
    timeout only ends a test that would otherwise hang)"""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if cond():
            return True
        time.sleep(0.05)
    print(f"gave up waiting for {what}")
    return False


refusals = 0


def refused(name, want, where):
    """RECORD_START name: exit 1, pamhild's reason on stderr and in its ServerStatus, counted"""
    global refusals
    before = status().get("rejected", {}).get("server_command", -1)
    p = pamctl("record-server", "start", name)
    refusals += 1
    check(p.returncode == 1 and want in p.stderr and "refused (server_command)" in p.stderr,
          f"{where}: RECORD_START {name!r} refused: {p.stderr.strip()}")
    st = status()
    check(st.get("command_status") == REFUSED and want in st.get("command_reason", ""),
          f"{where}: ServerStatus answers it (status {st.get('command_status')}, "
          f"reason {st.get('command_reason')!r})")
    check(st.get("rejected", {}).get("server_command") == before + 1,
          f"{where}: counted in rejected[server_command] ({before} -> "
          f"{st.get('rejected', {}).get('server_command')})")


def contiguous(path):
    rows = read_csv(path)
    periods = [int(r["period"]) for r in rows]
    return periods, all(b == a + 1 for a, b in zip(periods, periods[1:]))


# ---- 1. with the operator's --record running ---------------------------------------------
srv = Server(["--rate", "1000", "--record", oprec, "--record-dir", rec], domain)
if not check(srv.wait_ready(), "pamhild started with --record and [log] record_dir"):
    srv.dump()
    finish()
before = snapshot()

refused(etc_name, "not a path: no '/'", "1")
refused("../x.csv", "not a path: no '/'", "1")
refused("", "needs a file name", "1")
size_at_refusal = os.path.getsize(oprec)
refused("fresh.csv", "a recording is running: oprec.csv (--record); RECORD_STOP first", "1")
check(not os.path.exists(os.path.join(rec, "fresh.csv")), "1: fresh.csv not created while --record runs")
check(wait_for(lambda: os.path.getsize(oprec) > size_at_refusal + 100000, "the --record file to grow"),
      f"1: the --record file keeps growing after the refusals ({size_at_refusal} -> "
      f"{os.path.getsize(oprec)} bytes)")
periods_before_stop = status().get("periods", 0)
p = pamctl("record-server", "stop")
check(p.returncode == 0 and "stopped recording" in p.stdout, f"1: RECORD_STOP: {p.stdout.strip()}")
check(wait_for(lambda: "the --record recording" in srv.text(), "the stop's log line"),
      "1: RECORD_STOP of the --record recording is logged as such")
periods, gapless = contiguous(oprec)
check(periods and periods[0] <= 2 and gapless and periods[-1] >= periods_before_stop,
      f"1: the --record file kept every period from the first on ({periods[0] if periods else None}.."
      f"{periods[-1] if periods else None}, no gap: {gapless}, >= {periods_before_stop})")

# ---- 2. nothing recording: a symbolic link, an existing file ----------------------------
refused("link.csv", "is a symbolic link", "2")
check(not os.path.exists(escape) and os.listdir(outside) == [], "2: the link's target outside REC not created")
refused("existing.csv", "exists: a recording never replaces a file", "2")
with open(existing, "rb") as f:
    check(f.read() == EXISTING_BYTES, "2: the existing file's bytes unchanged")

# ---- 3. a valid name ----------------------------------------------------------------------
good = os.path.join(rec, "good.csv")
p = pamctl("record-server", "start", "good.csv")
check(p.returncode == 0 and "records into good.csv" in p.stdout, f"3: RECORD_START good.csv: {p.stdout.strip()}")
st = status()
check(st.get("command_status") == 0 and st.get("command_reason") == "" and st.get("recording") is True,
      f"3: ServerStatus answers it as done, recording ({st.get('command_status')}, {st.get('recording')})")
mode = os.stat(good).st_mode & 0o7777 if os.path.exists(good) else None
check(mode == 0o640, f"3: good.csv in REC with mode 0640 ({oct(mode) if mode is not None else 'absent'})")
p0 = st.get("periods", 0)
wait_for(lambda: status().get("periods", 0) > p0 + 1000, "1000 periods")
refused("another.csv", "a recording is running: good.csv (RECORD_START); RECORD_STOP first", "3")
p1 = status().get("periods", 0)
p = pamctl("record-server", "stop")
check(p.returncode == 0, f"3: RECORD_STOP: {p.stdout.strip()}")
periods, gapless = contiguous(good)
check(len(periods) > 1000 and gapless and periods[0] <= p0 + 1 and periods[-1] >= p1,
      f"3: good.csv holds every period while it ran ({periods[0] if periods else None}.."
      f"{periods[-1] if periods else None}, {len(periods)} rows, no gap: {gapless}; "
      f"ServerStatus periods {p0} at the start, {p1} before the stop)")
final = status()
check(final.get("rejected", {}).get("server_command") == refusals,
      f"every refusal counted once: rejected[server_command] = {final.get('rejected', {}).get('server_command')}"
      f" of {refusals}")
srv.stop()
check(srv.returncode == 0, f"pamhild exit status {srv.returncode}")
if srv.returncode != 0:
    srv.dump()

# ---- 4. nothing outside REC created or changed -------------------------------------------
after = snapshot()
expected_new = {good}
# the --record file grew; REC itself has a new entry (its mtime): both expected
changed = {k for k in before if k in after and before[k] != after[k] and k not in (oprec, rec)}
check(set(after) - set(before) == expected_new,
      f"4: the only new entry is REC/good.csv ({sorted(set(after) - set(before))})")
check(not changed, f"4: no entry but the --record file changed ({sorted(changed)})")
check(before.get(existing) == after.get(existing) and before.get(link) == after.get(link),
      "4: the existing file and the link: same mtime and size")
check(not os.path.exists(etc_name), f"4: {etc_name} does not exist")
check(not os.path.exists(os.path.join(root, "x.csv")), "4: ../x.csv (from the server's directory) does not exist")

# ---- 5. no record_dir; a record_dir that is not a directory ------------------------------
srv = Server(["--rate", "1000"], domain)
if check(srv.wait_ready(), "5: pamhild started without a record_dir"):
    p = pamctl("record-server", "start", "x.csv")
    check(p.returncode == 1 and "set [log] record_dir" in p.stderr,
          f"5: RECORD_START without a record_dir refused: {p.stderr.strip()}")
    st = status()
    check(st.get("rejected", {}).get("server_command") == 1 and st.get("command_status") == REFUSED,
          f"5: counted and answered ({st.get('rejected', {}).get('server_command')}, {st.get('command_status')})")
    check(os.listdir(work) == [], f"5: nothing created in the server's directory ({os.listdir(work)})")
    srv.stop()
    check(srv.returncode == 0, f"5: pamhild exit status {srv.returncode}")
for bad, want in ((existing, f"[log] record_dir = {existing}: Not a directory"),
                  (os.path.join(root, "missing"), f"[log] record_dir = {root}/missing: No such file or directory")):
    p = subprocess.run([PAMHILD, "--domain", str(domain), "--set", f"log.record_dir={bad}"], capture_output=True,
                       text=True, timeout=60)
    lines = [ln for ln in p.stderr.splitlines() if "pamhild: " in ln and want in ln]
    check(p.returncode == 1 and len(lines) == 1, f"5: record_dir {bad}: exit {p.returncode}, one line '{want}'")

finish()
