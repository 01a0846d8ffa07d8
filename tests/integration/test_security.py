#!/usr/bin/env python3
"""test_security.py DOMAIN - DDS Security end to end (docs/security.md), with
keys pamhil-keys makes here, on DOMAIN and DOMAIN + 1:

- a secured pamhild (sim): a participant without credentials, one with a
  certificate of another CA, and an observer each get no ValveCommand applied
  (ServerStatus.commands_applied stays 0; the server's PlantState writer never
  matches the first two; the observer's ValveCommand writer is refused), nor
  does a revoked controller that skips its own check (the server has the
  CRL pamhil-keys revoke wrote); the
  observer reads PlantState; a controller cannot create a ServerCommand writer
  (an operator can, and it matches);
- on the wire (AF_PACKET on lo, root): the bytes of a distinctive load mass
  (PlantState.load_kg as an IEEE double) are absent with security, present without;
- lockstep: a controller identity runs pamctl scenario lift-lower, and its
  figures equal the unsecured run's;
- rig mode without keys and without [dds] insecure = true exits non-zero with
  one line saying why, before its CAN bus; with insecure = true it passes that
  check, says so loudly, and stops at the (bogus) CAN interface instead;
- a missing, expired, corrupt, wrongly signed or revoked file: pamhild and pamctl exit
  non-zero with one line naming the file and the reason.
Nothing waits a fixed time for a result: every wait is on a condition."""
import json
import os
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(__file__))
from harness import BRIDGE, BUILD, PAMCTL, PAMHILD, TESTCLIENT, Bridge, Server, check, finish, run  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 200
KEYS = os.path.join(BUILD, "server", "pamhil-keys", "pamhil-keys")
PAMHIL_TEST = os.path.join(BUILD, "server", "pamhil-test", "pamhil-test")
CASE = """suite: security
name: pid-step
duration: 3
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-pid 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration} {security}"
reference:
  - {at: 0, hold: 0.8}
faults:
  - {at: 2.5, kind: load, value: 31}
expect:
  - settle: {value: 0.8, tolerance: 0.01, by: 1.5}
  - {name: load-applied, value: {signal: load_kg, at: 2.6, min: 30.99, max: 31.01}}
  - no_trip: {}
  - no_rejected: {}
"""
LOAD_KG = 23.456789012345  # PlantState.load_kg: the distinctive value looked for on the wire
tmp = tempfile.mkdtemp(prefix="pamhil-security-")
K, K2 = os.path.join(tmp, "keys"), os.path.join(tmp, "other-ca")


def keys(*args):
    run([KEYS] + list(args))


def make_keys():
    keys("init", K)
    keys("init", K2)
    for name, role in (("srv", "server"), ("ctl", "controller"), ("op", "operator"), ("obs", "observer")):
        keys("add", K, name, role)
    keys("add", K2, "stranger", "controller")
    keys("add", K, "old", "controller", "--days", "1", "--start-offset", "-172800")
    # corrupt: a controller whose key file is garbage
    shutil.copytree(os.path.join(K, "ctl"), os.path.join(K, "corrupt"))
    open(os.path.join(K, "corrupt", "key.pem"), "w").write("not a key\n")
    # wrongly signed: a controller's permissions signed by the other CA
    shutil.copytree(os.path.join(K, "ctl"), os.path.join(K, "forged"))
    run(["openssl", "smime", "-sign", "-text", "-in", os.path.join(K, "forged", "permissions.xml"),
         "-out", os.path.join(K, "forged", "permissions.p7s"), "-signer", os.path.join(K2, "permissions-ca.pem"),
         "-inkey", os.path.join(K2, "permissions-ca.key")])


def make_self_signed():
    """a controller that signed itself an operator's permissions with its own key (CVE-2023-24011's
    attack: its certificate chains to the identity CA)"""
    d = os.path.join(K, "selfop")
    shutil.copytree(os.path.join(K, "ctl"), d)
    op = open(os.path.join(K, "op", "permissions.xml")).read()
    subj = open(os.path.join(K, "ctl", "permissions.xml")).read().split("<subject_name>")[1].split("</subject_name>")[0]
    open(os.path.join(d, "permissions.xml"), "w").write(
        op.split("<subject_name>")[0] + "<subject_name>" + subj + "</subject_name>" + op.split("</subject_name>")[1])
    run(["openssl", "smime", "-sign", "-text", "-in", os.path.join(d, "permissions.xml"), "-out",
         os.path.join(d, "permissions.p7s"), "-signer", os.path.join(d, "cert.pem"), "-inkey", os.path.join(d, "key.pem")])
    return d


def make_revoked():
    """K/gone revoked (K/crl.pem); a copy of its home without the CRL, as a
    client that skipped the check would have it"""
    keys("add", K, "gone", "controller")
    keys("revoke", K, "gone")
    home = os.path.join(tmp, "gone-home")
    os.makedirs(home)
    for f in ("ca.pem", "permissions-ca.pem", "governance.p7s"):
        shutil.copy(os.path.join(K, f), home)
    shutil.copytree(os.path.join(K, "gone"), os.path.join(home, "gone"))
    return os.path.join(home, "gone")


def ctl_json(dom, ident, *args, timeout=30):
    sec = ["--security", ident] if ident else []
    r = run([PAMCTL, "--domain", str(dom), "--timeout", "20"] + sec + list(args), timeout=timeout, check_rc=False)
    try:
        return json.loads(r.stdout), r
    except ValueError:
        return None, r


def probe(dom, ident, what, seconds):
    sec = ["--security", ident] if ident else []
    r = run([TESTCLIENT, "--domain", str(dom)] + sec + ["probe", what, str(seconds)], timeout=seconds + 60,
            check_rc=False)
    return json.loads(r.stdout) if r.returncode == 0 and r.stdout.strip() else None


class Capture:
    """UDP payloads on lo, from a raw AF_PACKET socket (root), until stop()"""

    def __init__(self):
        self.data = bytearray()
        self.packets = 0
        self.sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(0x0003))
        self.sock.bind(("lo", 0))
        self.sock.settimeout(0.2)
        self.running = True
        self.thread = threading.Thread(target=self.loop, daemon=True)
        self.thread.start()

    def loop(self):
        while self.running:
            try:
                frame, addr = self.sock.recvfrom(65535)
            except socket.timeout:
                continue
            if addr[2] == socket.PACKET_OUTGOING:
                continue  # each loopback packet is seen twice
            ip = frame[14:]
            if len(ip) < 28 or ip[0] >> 4 != 4 or ip[9] != 17:
                continue
            ihl = (ip[0] & 15) * 4
            self.data += ip[ihl + 8:]
            self.packets += 1

    def stop(self):
        self.running = False
        self.thread.join()
        self.sock.close()
        return bytes(self.data)


def wait_for(pred, timeout=60, step=0.1):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        v = pred()
        if v:
            return v
        time.sleep(step)
    return None


def wire_run(dom, secured):
    """a sim server carrying LOAD_KG, an observer reading states; the UDP payloads seen meanwhile"""
    sec_srv = ["--security", os.path.join(K, "srv")] if secured else []
    cap = Capture()
    srv = Server(["--mode", "sim", "--set", f"plant.m={LOAD_KG!r}"] + sec_srv, dom)
    ok = srv.wait_ready()
    pr = probe(dom, os.path.join(K, "obs") if secured else None, "none", 2) if ok else None
    data = cap.stop()
    srv.stop()
    return pr, data, cap.packets


def test_access(dom):
    srv = Server(["--mode", "sim", "--security", os.path.join(K, "srv")], dom)
    if not check(srv.wait_ready(), "a secured pamhild (sim) starts"):
        srv.dump()
        return
    st, _ = ctl_json(dom, os.path.join(K, "obs"), "status", "--json")
    check(st is not None and st["secured"] is True and st["insecure"] is False,
          f"ServerStatus, read by an observer: secured true, insecure false ({st and (st['secured'], st['insecure'])})")
    for who, ident in (("no credentials", None), ("another CA's certificate", os.path.join(K2, "stranger"))):
        p = probe(dom, ident, "valve", 4)
        print(f"{who}: {p}")
        check(p is not None and p["writer_matched"] == 0 and p["reader_matched"] == 0 and p["states"] == 0,
              f"{who}: its ValveCommand writer and PlantState reader never match the server, no state received")
    p = probe(dom, gone_elsewhere, "valve", 4)
    print(f"revoked (its own copy without the CRL): {p}")
    check(p is not None and p["writer_matched"] == 0 and p["reader_matched"] == 0 and p["states"] == 0,
          "a revoked controller: the server (with crl.pem) never matches it")
    p = probe(dom, os.path.join(K, "obs"), "valve", 4)
    print(f"observer: {p}")
    check(p is not None and p["writer"] == "refused" and "Security" in p["writer_error"],
          "observer: its ValveCommand writer is refused (Not Allowed By Security)")
    check(p is not None and p["reader_matched"] >= 1 and p["states"] > 0,
          f"observer: reads PlantState ({p and p['states']} states)")
    st, _ = ctl_json(dom, os.path.join(K, "obs"), "status", "--json")
    check(st is not None and st["commands_applied"] == 0,
          f"after all four: ServerStatus.commands_applied = {st and st['commands_applied']} (0)")
    p = probe(dom, os.path.join(K, "ctl"), "command", 2)
    print(f"controller, ServerCommand: {p}")
    check(p is not None and p["writer"] == "refused" and "Security" in p["writer_error"],
          "controller: its ServerCommand writer is refused at creation (Not Allowed By Security)")
    r = run([TESTCLIENT, "--domain", str(dom), "--security-unchecked", self_signed, "probe", "command", "6"],
            timeout=90, check_rc=False)
    p = json.loads(r.stdout) if r.returncode == 0 and r.stdout.strip() else None
    print(f"controller with self-signed operator permissions, unchecked: {p} {r.stderr.strip()}")
    how = "its own Cyclone refuses the participant (the signer is not the permissions CA)" if p is None \
        else f"its ServerCommand writer {p['writer']}, matched {p['writer_matched']}"
    check(p is None or p["writer_matched"] == 0,
          f"a controller that signed itself operator permissions gets no ServerCommand to the server: {how}")
    p = probe(dom, os.path.join(K, "op"), "command", 10)
    print(f"operator, ServerCommand: {p}")
    check(p is not None and p["writer"] == "created" and p["writer_matched"] >= 1,
          "operator: its ServerCommand writer matches the server (the permissions are what refuse the controller)")
    srv.stop()
    check(srv.returncode == 0, f"secured pamhild stops cleanly ({srv.returncode})")


def test_wire(dom):
    if os.geteuid() != 0:
        print("skip the capture: AF_PACKET needs root")
        return
    needle = struct.pack("<d", LOAD_KG)
    p, plain, n_plain = wire_run(dom, False)
    check(p is not None and p["states"] > 0, f"unsecured: the client received states ({p and p['states']})")
    check(needle in plain, f"unsecured: load_kg {LOAD_KG} as an IEEE double is in the UDP payloads "
                           f"({n_plain} packets, {len(plain)} bytes)")
    p, sec, n_sec = wire_run(dom, True)
    check(p is not None and p["states"] > 0, f"secured: the observer received states ({p and p['states']})")
    check(needle not in sec and n_sec > 0, f"secured: it is not in the UDP payloads ({n_sec} packets, {len(sec)} bytes)")


def lift_lower(dom, srv_ident, ctl_ident):
    args = ["--mode", "lockstep"] + (["--security", srv_ident] if srv_ident else [])
    srv = Server(args, dom)
    if not srv.wait_ready():
        srv.dump()
        return None
    got, r = ctl_json(dom, ctl_ident, "scenario", "lift-lower", "--json", timeout=240)
    if got is None:
        print(r.stdout, r.stderr)
    srv.stop()
    return got


def test_lift_lower(dom):
    plain = lift_lower(dom, None, None)
    secured = lift_lower(dom, os.path.join(K, "srv"), os.path.join(K, "ctl"))
    print(f"unsecured: {plain}\nsecured:   {secured}")
    check(plain is not None and secured is not None and plain == secured,
          "lockstep lift-lower: a controller identity's figures equal the unsecured run's")


def one_line_failure(who, cmd, want):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    print(f"{who}: rc {r.returncode}: {lines}")
    check(r.returncode != 0 and len(lines) == 1 and all(w in lines[0] for w in want),
          f"{who}: exit {r.returncode}, one line naming {want}")


def test_rig_mode(dom):
    one_line_failure("rig mode without keys", [PAMHILD, "--domain", str(dom), "--mode", "rig", "--can", "bogus0"],
                     ["rig refuses to run without DDS Security", "insecure = true"])
    r = subprocess.run([PAMHILD, "--domain", str(dom), "--mode", "rig", "--can", "bogus0", "--set", "dds.insecure=true"],
                       capture_output=True, text=True, timeout=60)
    print(r.stderr)
    check(r.returncode != 0 and "WARNING: rig mode WITHOUT DDS Security" in r.stderr and "bogus0" in r.stderr,
          "rig mode with insecure = true: the loud line, then it stops at the bogus CAN interface")


def test_bad_files(dom):
    cases = [("missing", os.path.join(K, "nobody"), ["nobody", "missing"]),
             ("expired", os.path.join(K, "old"), ["old/cert.pem", "expired"]),
             ("corrupt", os.path.join(K, "corrupt"), ["corrupt/key.pem", "corrupt"]),
             ("wrongly signed", os.path.join(K, "forged"), ["forged/permissions.p7s", "wrongly signed"]),
             ("revoked", os.path.join(K, "gone"), ["gone/cert.pem", "revoked"]),
             ("self-signed permissions", os.path.join(K, "selfop"), ["selfop/permissions.p7s", "wrongly signed"])]
    for what, ident, want in cases:
        one_line_failure(f"pamhild, {what}", [PAMHILD, "--domain", str(dom), "--security", ident], want)
        one_line_failure(f"pamctl, {what}", [PAMCTL, "--domain", str(dom), "--security", ident, "status"], want)


def test_bench(dom):
    """pamhil-test: its own participants (operator; the fault schedule confirmed through the client),
    the case's pamhild (server), {security} (controller)"""
    case = os.path.join(tmp, "case.yaml")
    open(case, "w").write(CASE)
    out = os.path.join(tmp, "bench")
    r = run([PAMHIL_TEST, "run", case, "--domain-base", str(dom), "--out", out, "--security", os.path.join(K, "op"),
             "--server-security", os.path.join(K, "srv"), "--controller-security", os.path.join(K, "ctl")],
            timeout=300, check_rc=False)
    print(r.stdout)
    slog = open(os.path.join(out, "security", "pid-step", "server.log")).read() \
        if os.path.exists(os.path.join(out, "security", "pid-step", "server.log")) else ""
    check(r.returncode == 0 and "DDS Security: identity" in slog,
          f"pamhil-test: a secured case passes (exit {r.returncode}; the server ran secured)")
    one_line_failure("pamhil-test, expired --controller-security",
                     [PAMHIL_TEST, "run", case, "--domain-base", str(dom), "--out", out,
                      "--controller-security", os.path.join(K, "old")], ["old/cert.pem", "expired"])


def test_bridge(dom):
    srv = Server(["--mode", "sim", "--security", os.path.join(K, "srv")], dom)
    srv.wait_ready()
    br = Bridge(dom, 18765 + dom % 100, ["--security", os.path.join(K, "obs")])
    check(br.wait_ready(), "pamhil-bridge starts with an observer identity")
    br.stop()
    srv.stop()
    one_line_failure("pamhil-bridge, wrongly signed", [BRIDGE, "--domain", str(dom), "--security",
                                                       os.path.join(K, "forged")], ["forged/permissions.p7s", "wrongly signed"])


make_keys()
gone_elsewhere = make_revoked()
self_signed = make_self_signed()
test_bad_files(domain)
test_rig_mode(domain)
test_access(domain)
test_wire(domain + 1)
test_lift_lower(domain + 1)
test_bench(domain)
test_bridge(domain + 1)
shutil.rmtree(tmp, ignore_errors=True)
finish()
