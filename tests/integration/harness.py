"""harness.py - process plumbing shared by pamhil's integration tests:
start pamhild (pinned to loopback by CYCLONEDDS_URI, a DDS domain of the
test's own), run clients, stop with a signal and check how it went.
Timings are never asserted as deadlines here: the machine stalls now and
then, and the tests check behaviour, not speed."""
import atexit
import os
import signal
import subprocess
import sys
import tempfile
import time

BUILD = os.environ.get("PAMHIL_BUILD_ROOT", os.path.join(os.path.dirname(__file__), "../../build"))
SOURCE = os.environ.get("PAMHIL_SOURCE_ROOT", os.path.join(os.path.dirname(__file__), "../.."))
PAMHILD = os.path.join(BUILD, "server", "pamhild", "pamhild")
TESTCLIENT = os.path.join(BUILD, "tests", "integration", "pamhil_testclient")
PAMCTL = os.path.join(BUILD, "server", "pamctl", "pamctl")
PAMSIM = os.path.join(BUILD, "server", "pamsim", "pamsim")

if "CYCLONEDDS_URI" not in os.environ:
    os.environ["CYCLONEDDS_URI"] = "file://" + os.path.join(SOURCE, "tests", "cyclonedds-loopback.xml")

failures = []


def check(cond, what):
    """Record one assertion; print it either way so the log tells the story."""
    print(("ok    " if cond else "FAIL  ") + what, flush=True)
    if not cond:
        failures.append(what)
    return cond


def finish():
    if failures:
        print(f"{len(failures)} check(s) failed", flush=True)
        sys.exit(1)
    print("all checks passed", flush=True)
    sys.exit(0)


_RUNNING = []


@atexit.register
def _stop_leftovers():
    """A test that ends early (a failed command raises SystemExit) must not
    leave its servers on their fixed domain: the next test there would talk
    to them."""
    for b in _RUNNING:
        if b.proc.poll() is None:
            try:
                os.kill(b.target_pid(), signal.SIGKILL)  # a prefix's (strace's) child too
            except OSError:
                pass
            b.proc.kill()
            b.proc.wait()


class Background:
    """A program in the background; its stdout and stderr go to a log file.
    ready_word: the log line that says it is up (wait_ready). Killed at the
    test's exit if still running."""

    name = "program"
    ready_word = None

    def __init__(self, cmd, env=None, prefix=None):
        self.prefix = prefix
        self.log = tempfile.NamedTemporaryFile(prefix=self.name + "-", suffix=".log", delete=False)
        e = dict(os.environ)
        e.update(env or {})
        print("+ " + " ".join(cmd), flush=True)
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT, env=e)
        self.returncode = None
        _RUNNING.append(self)

    def text(self):
        with open(self.log.name, errors="replace") as f:
            return f.read()

    def wait_ready(self, timeout=20):
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            if self.ready_word in self.text():
                return True
            if self.proc.poll() is not None:
                break
            time.sleep(0.05)
        print(self.text())
        return False

    def target_pid(self):
        """the program's pid: the process itself, or the child of a prefix (strace)"""
        if not self.prefix:
            return self.proc.pid
        try:
            with open(f"/proc/{self.proc.pid}/task/{self.proc.pid}/children") as f:
                kids = f.read().split()
            return int(kids[0]) if kids else self.proc.pid
        except OSError:
            return self.proc.pid

    def stop(self, sig=signal.SIGTERM, timeout=20):
        if self.proc.poll() is None:
            os.kill(self.target_pid(), sig)
        return self.wait(timeout)

    def wait(self, timeout=60):
        try:
            self.returncode = self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.returncode = self.proc.wait()
        return self.returncode

    def dump(self):
        head = f"---- {self.name} log ----"
        print(head + "\n" + self.text() + "-" * len(head), flush=True)


class Server(Background):
    """pamhild in the background; its stderr goes to a log file."""

    name = "pamhild"
    ready_word = "serving rig"

    def __init__(self, args, domain, prefix=None, env=None):
        self.domain = domain
        super().__init__((prefix or []) + [PAMHILD, "--domain", str(domain)] + list(args), env, prefix)


def run(cmd, timeout=60, check_rc=True):
    print("+ " + " ".join(cmd), flush=True)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if r.stderr:
        sys.stdout.write(r.stderr)
    if check_rc and r.returncode != 0:
        print(r.stdout)
        raise SystemExit(f"command failed ({r.returncode}): {' '.join(cmd)}")
    return r


def client(domain, *args, timeout=60, check_rc=True):
    return run([TESTCLIENT, "--domain", str(domain)] + [str(a) for a in args], timeout, check_rc)


def read_csv(path):
    import csv
    with open(path) as f:
        return list(csv.DictReader(f))


# ---- the soak tests (tests/integration/test_soak_short.py, test_netns_loss.py,
# test_restart_*.py): one pamhil-soak run each, judged from its JSON summary

def soak_cli(default_domain, *extra):
    """--domain and --soak (the pamhil-soak to run), plus extra (name, type, default)
    options; skips (77) without root: the soak pins SCHED_FIFO threads."""
    import argparse
    ap = argparse.ArgumentParser()
    ap.add_argument("--domain", type=int, default=default_domain)
    ap.add_argument("--soak", default=os.path.join(BUILD, "tests", "soak", "pamhil-soak"))
    for name, kind, default in extra:
        ap.add_argument(name, type=kind, default=default)
    a = ap.parse_args()
    if os.geteuid() != 0:
        print("SKIP: the soak pins SCHED_FIFO threads to cores (needs root)")
        sys.exit(77)
    return a


def run_soak(a, prefix, duration_s, args, skip_on_77=None):
    """Run pamhil-soak for duration_s with args (--duration, --domain, --json and
    --keep are added); check its exit status; return (summary dict, workdir).
    (None, workdir) when it failed. skip_on_77: the SKIP line when
    pamhil-soak says it cannot run here (exit 77)."""
    import json
    out = tempfile.mkdtemp(prefix=prefix)
    work = os.path.join(out, "work")
    js = os.path.join(out, "summary.json")
    cmd = [sys.executable, a.soak, "--duration", f"{duration_s:g}", "--domain", str(a.domain)] + list(args) + \
          ["--json", js, "--keep", work]
    print("+ " + " ".join(cmd), flush=True)
    r = subprocess.run(cmd, timeout=duration_s + 150)
    if r.returncode == 77 and skip_on_77:
        print("SKIP: " + skip_on_77)
        sys.exit(77)
    check(r.returncode == 0, f"pamhil-soak exit status {r.returncode}")
    if r.returncode != 0 or not os.path.exists(js):
        return None, work
    return json.load(open(js)), work


# ---- the Foxglove bridge tests (test_bridge_*.py): pamhil-bridge and the
# npm clients of tests/js (installed by scripts/install-deps.sh: npm ci)

BRIDGE = os.path.join(BUILD, "server", "pamhil-bridge", "pamhil-bridge")
JS = os.path.join(SOURCE, "tests", "js")
PID = os.path.join(BUILD, "examples", "pamhil-pid")


def js_ready():
    """tests/js/node_modules, as scripts/install-deps.sh installed it; exits 77
    (skip) with the reason when it is missing"""
    if os.path.isdir(os.path.join(JS, "node_modules", "@foxglove", "ws-protocol")):
        return
    # scripts/install-deps.sh runs npm ci from the lock; where it could not (no
    # npm, or the registry unreachable) the clients no one here wrote are
    # missing and this test cannot judge anything: it skips, saying why
    print("SKIP: tests/js/node_modules is missing (scripts/install-deps.sh runs npm ci; it failed or "
          "npm is missing): the npm clients (@foxglove/ws-protocol, puppeteer-core, @mcap/core) are not installed",
          flush=True)
    sys.exit(77)


class Bridge(Background):
    """pamhil-bridge in the background on port; its stderr goes to a log file."""

    name = "pamhil-bridge"
    ready_word = "serving DDS domain"

    def __init__(self, domain, port, args=()):
        self.port = port
        self.url = f"ws://127.0.0.1:{port}/"
        super().__init__([BRIDGE, "--domain", str(domain), "--port", str(port)] + list(args))

    def rss_kb(self):
        with open(f"/proc/{self.proc.pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        return 0

    def cpu_s(self):
        with open(f"/proc/{self.proc.pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def alive(self):
        return self.proc.poll() is None


def node(script, *args, timeout=180, stdin=None):
    """Run tests/js/SCRIPT with node; its RESULT line as a dict (None if none)."""
    import json
    cmd = ["node", os.path.join(JS, script)] + [str(a) for a in args]
    print("+ " + " ".join(cmd), flush=True)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=JS, stdin=stdin)
    out = None
    for line in r.stdout.splitlines():
        if line.startswith("RESULT "):
            out = json.loads(line[7:])
        else:
            print("  | " + line)
    if r.stderr:
        sys.stdout.write("".join("  ! " + ln + "\n" for ln in r.stderr.splitlines()))
    if r.returncode != 0:
        print(f"  node exit status {r.returncode}", flush=True)
    return out
