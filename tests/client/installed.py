"""installed.py - a program built as a user of the installed libpamhil-client
builds it: `meson install --destdir D` of this build, then cc with only
`pkg-config --cflags --libs pamhil-client` (PKG_CONFIG_PATH and
PKG_CONFIG_SYSROOT_DIR into D), run with LD_LIBRARY_PATH into D. Shared by
tests/client/test_client_installed.py and tests/bench/bench_client.py."""
import glob
import os
import subprocess


def install(build, work, meson="meson"):
    """meson install into work/destdir: the pkg-config environment and the library directory"""
    dest = os.path.join(work, "destdir")
    subprocess.run([meson, "install", "-C", build, "--destdir", dest, "--no-rebuild", "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)
    pcs = glob.glob(os.path.join(dest, "**", "pamhil-client.pc"), recursive=True)
    libs = glob.glob(os.path.join(dest, "**", "libpamhil-client.so"), recursive=True)
    headers = glob.glob(os.path.join(dest, "**", "include", "pamhil", "client.h"), recursive=True)
    if not (pcs and libs and headers):
        raise RuntimeError(f"meson install put no pamhil-client.pc / libpamhil-client.so / pamhil/client.h "
                           f"into {dest} ({pcs}, {libs}, {headers})")
    env = {"PKG_CONFIG_PATH": os.path.dirname(pcs[0]), "PKG_CONFIG_SYSROOT_DIR": dest}
    return env, os.path.dirname(libs[0])


def compile_program(source, out, pc_env, cc="cc"):
    """cc SOURCE $(pkg-config --cflags --libs pamhil-client) -lm: the flags as a user gets them"""
    env = dict(os.environ)
    env.update(pc_env)
    flags = subprocess.run(["pkg-config", "--cflags", "--libs", "pamhil-client"], env=env, check=True,
                           capture_output=True, text=True).stdout.split()
    cmd = [cc, "-std=c17", "-O2", "-Wall", "-Wextra", "-Werror", source, "-o", out] + flags + ["-lm"]
    print("+ " + " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)
    return flags


def build_installed(build, work, source, meson="meson"):
    """the program `source` against the installed library: (exe, environment to run it with)"""
    pc_env, libdir = install(build, work, meson)
    exe = os.path.join(work, os.path.splitext(os.path.basename(source))[0])
    flags = compile_program(source, exe, pc_env)
    run_env = dict(os.environ)
    run_env["LD_LIBRARY_PATH"] = libdir + (":" + run_env["LD_LIBRARY_PATH"] if run_env.get("LD_LIBRARY_PATH") else "")
    return exe, run_env, flags
