#!/usr/bin/env python3
"""The web console in headless Chromium (Debian's chromium, driven by npm
puppeteer-core), served by pamhil-bridge (issue 12): the X_M plot's last
value changes over two seconds while the example PID controller moves the
plant; a separation injected with `pamctl disturb separate` shows the trip
and its cause (the badge, the cause, the list of trips); the console's reset
button brings the state back to normal. Saves the screenshot of the tripped
console as docs/console.png when PAMHIL_SCREENSHOT=1 (else into a temporary
directory). Skips (77) only when chromium is not installed, which
scripts/install-deps.sh installs (scripts/packages.txt)."""
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
import harness  # noqa: E402
from harness import PAMCTL, PID, SOURCE, Bridge, Server, check, finish, js_ready, node  # noqa: E402

domain = int(sys.argv[1]) if len(sys.argv) > 1 else 76
port = 18700 + domain
chromium = shutil.which("chromium")
if chromium is None:
    print("SKIP: /usr/bin/chromium is missing (Debian package chromium: scripts/install-deps.sh installs it)")
    sys.exit(77)
js_ready()
bundled = os.path.join(harness.BUILD, "web", "console", "uPlot.iife.min.js")
if not os.path.isfile(bundled) or "PAMHIL_UPLOT_MISSING" in open(bundled, errors="replace").read():
    print("SKIP: the web console was built without uPlot (npm ci in web/console failed: registry unreachable?)")
    sys.exit(77)
shot = os.path.join(SOURCE, "docs", "console.png") if os.environ.get("PAMHIL_SCREENSHOT") == "1" else \
    os.path.join(tempfile.mkdtemp(prefix="pamhil-console-"), "console.png")

# a 1 s watchdog: Chromium starting on two cores can stall a controller
srv = Server(["--rate", "1000", "--set", "safety.watchdog_timeout_s=1.0"], domain)
if not check(srv.wait_ready(), "pamhild started"):
    finish()
br = Bridge(domain, port, ["--allow-publish"])
if not check(br.wait_ready(), "pamhil-bridge started"):
    srv.stop()
    finish()
r = node("console_test.mjs", f"http://127.0.0.1:{port}/", chromium, PAMCTL, PID, domain, shot, timeout=300)
check(r is not None, "the browser test ran to the end")
if r is not None:
    print(f"# X_M in the plot: {r['xm_before']} -> {r['xm_after_2s']} over 2 s", flush=True)
    check(r["state_before"] == "NORMAL", f"the console shows the state: {r['state_before']}")
    check(r["xm_after_2s"] is not None and abs(r["xm_after_2s"] - r["xm_before"]) > 0.05,
          f"the X_M plot's last value moved: {r['xm_before']} -> {r['xm_after_2s']} ({r['last_xm_text']} shown)")
    check(r["faults_visible"], "fault buttons shown (the bridge allows publishing)")
    check(r["state_before_separation"] == "NORMAL", "normal before the separation")
    check(r["state_tripped"] == "TRIPPED" and "load_separation" in r["cause_shown"],
          f"the separation shows the trip and its cause: {r['state_tripped']}, {r['cause_shown']}")
    check(r["trip_listed"] == "load_separation", f"the list of trips names it: {r['trip_listed']}")
    check(r["state_after_reset"] == "NORMAL", f"the reset button brought it back to normal "
          f"({r['reset_presses']} presses): {r['log'][:2]}")
    check(os.path.getsize(shot) > 10000, f"screenshot saved: {shot}")
br.stop()
srv.stop()
check(br.returncode == 0, f"pamhil-bridge exit status {br.returncode}")
finish()
