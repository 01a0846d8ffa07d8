"""test_installed.py DOMAIN - the pamhil package as `meson install` puts it:
installed with --destdir D, Debian's python3 imports it from D's
dist-packages with the library found by its soname (LD_LIBRARY_PATH into D,
no PAMHIL_CLIENT_LIBRARY, no build tree on the path), and the Python PID
(examples/python/pid.py) runs on it against a lockstep pamhild.

usage: /usr/bin/python3 tests/python/test_installed.py DOMAIN [MESON]   (meson test python_installed)
"""
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "integration"))
import harness  # noqa: E402
from harness import check, finish  # noqa: E402

DOMAIN = int(sys.argv[1]) if len(sys.argv) > 1 else 111
MESON = sys.argv[2] if len(sys.argv) > 2 else "meson"
PID = os.path.join(harness.SOURCE, "examples", "python", "pid.py")


def main():
    dest = tempfile.mkdtemp(prefix="pamhil-python-install-")
    try:
        installed(dest)
    finally:
        shutil.rmtree(dest, ignore_errors=True)


def installed(dest):
    r = subprocess.run([MESON, "install", "-C", harness.BUILD, "--destdir", dest, "--no-rebuild", "--quiet"],
                       capture_output=True, text=True, timeout=600)
    if not check(r.returncode == 0, f"meson install --destdir {dest} (exit {r.returncode})"):
        print(r.stdout + r.stderr)
        return
    inits = glob.glob(os.path.join(dest, "**", "dist-packages", "pamhil", "__init__.py"), recursive=True)
    libs = glob.glob(os.path.join(dest, "**", "libpamhil-client.so.0"), recursive=True)
    if not check(len(inits) == 1 and len(libs) == 1, f"installed: {inits} and {libs}"):
        return
    purelib = os.path.dirname(os.path.dirname(inits[0]))
    rel = "/" + os.path.relpath(purelib, dest)
    sources = sorted([os.path.basename(f) for f in glob.glob(os.path.join(harness.SOURCE, "python", "pamhil", "*.py"))]
                     + ["_install.py"])
    check(sorted(os.path.basename(f) for f in glob.glob(os.path.join(purelib, "pamhil", "*.py"))) == sources,
          f"every module of python/pamhil installed ({len(sources)})")
    site = subprocess.run(["/usr/bin/python3", "-c", "import sys; print('\\n'.join(sys.path))"],
                          capture_output=True, text=True, env={"PATH": os.environ.get("PATH", "")}).stdout.split()
    check(rel in site, f"{rel} is on Debian's python3 path")

    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PAMHIL_CLIENT_LIBRARY", "LD_LIBRARY_PATH")}
    env.update({"PYTHONPATH": purelib, "LD_LIBRARY_PATH": os.path.dirname(libs[0])})
    r = subprocess.run(["/usr/bin/python3", "-c", "import pamhil; print(pamhil.__file__); print(pamhil.version())"],
                       capture_output=True, text=True, env=env, cwd=dest, timeout=60)
    out = r.stdout.split()
    check(r.returncode == 0 and len(out) == 2 and out[0].startswith(purelib) and out[1] == "0.1.0",
          f"import pamhil from the install: {r.stdout.strip()!r} {r.stderr.strip()}")

    # no LD_LIBRARY_PATH, no ldconfig: the package's own record of the libdir (_install.py; here
    # pointed into D, as it points into the prefix after a plain `meson install`)
    with open(os.path.join(purelib, "pamhil", "_install.py")) as f:
        recorded = f.read()
    check(f'LIBDIR = "{"/" + os.path.relpath(os.path.dirname(libs[0]), dest)}"' in recorded,
          "_install.py records the install's libdir")
    with open(os.path.join(purelib, "pamhil", "_install.py"), "w") as f:
        f.write(f'LIBDIR = "{os.path.dirname(libs[0])}"\n')
    bare = {k: v for k, v in env.items() if k != "LD_LIBRARY_PATH"}
    r = subprocess.run(["/usr/bin/python3", "-c", "import pamhil; print(pamhil.version())"],
                       capture_output=True, text=True, env=bare, cwd=dest, timeout=60)
    check(r.returncode == 0 and r.stdout.strip() == "0.1.0",
          f"the library found from _install.py's LIBDIR alone: {r.stdout.strip()!r} {r.stderr.strip()[-200:]}")

    srv = harness.Server(["--mode", "lockstep", "--rate", "1000"], DOMAIN)
    if not check(srv.wait_ready(), "pamhild --mode lockstep is up"):
        return
    try:
        r = subprocess.run(["/usr/bin/python3", PID, "0.8", "--domain", str(DOMAIN), "--duration", "2", "--json",
                            "--timeout", "20"], capture_output=True, text=True, env=env, cwd=dest, timeout=300)
        check(r.returncode == 0, f"pid.py on the installed package: exit {r.returncode} {r.stderr.strip()}")
        if r.returncode == 0:
            res = json.loads(r.stdout)
            check(abs(res["final_position_m"] - 0.8) < 0.01 and res["tripped_states"] == 0 and res["steps"] == 2000,
                  f"it holds 0.8 m: final {res['final_position_m']:.4f} m, {res['steps']} steps, "
                  f"{res['real_time_factor']:.1f}x real time")
    finally:
        check(srv.stop() == 0, "pamhild stopped cleanly")


main()
finish()
