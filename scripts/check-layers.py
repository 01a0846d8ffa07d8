#!/usr/bin/env python3
"""check-layers.py - the include graph of pamhil's own sources and, given a
build directory, their link graph: no cycle between files, no cycle between
modules, and every module includes and links only the modules its layer may
(docs/architecture.md). Prints the module graph and exits 1 on a violation,
naming the file and the include or symbol.

    python3 scripts/check-layers.py [--build DIR] [--dot FILE]

A module is a source folder (plant, safety, idl, server/core, ...); every
folder with C sources outside tests/ is one. The generated IDL header
(pamhil.h) belongs to idl. System headers are ignored.
The link graph comes from `nm` on the objects of the build's own libraries
and programs (not the tests'): object A -> object B when A uses a symbol B
defines.
"""
import os
import re
import subprocess
import sys

TOP = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# the layers, bottom up; a module may include itself and what its entry names
ALLOWED = {
    "plant": set(),
    "safety": set(),
    "idl": set(),
    "server/security": set(),
    "server/can": set(),
    "server/mcap": {"idl"},
    "server/core": {"plant", "safety"},
    "server/rig": {"plant", "safety", "server/can", "server/core"},
    # the configuration schema: hil_core.h for enum hil_mode only (it links no server/core)
    "server/config": {"plant", "safety", "idl", "server/can", "server/core"},
    "server/pamhild": {"plant", "safety", "idl", "server/security", "server/can", "server/core",
                       "server/rig", "server/mcap", "server/config"},
    "server/pamctl": {"plant", "safety", "idl", "server/security", "server/mcap", "server/client"},
    "server/pamsim": {"plant", "safety", "idl", "server/core"},
    "server/pamrig-emu": {"plant", "server/can"},
    "server/pamhil-test": {"plant", "safety", "idl", "server/security", "server/config", "server/client"},
    "server/client": {"idl", "server/security"},
    "server/pamhil-bridge": {"idl", "server/security"},
    "examples": {"idl", "server/client"},
}
# folders whose sources are not a module's (tests link what they test)
NOT_MODULES = ("tests", "build", "subprojects")
GENERATED = {"pamhil.h": "idl"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def module_of(rel):
    for m in sorted(ALLOWED, key=len, reverse=True):
        if rel == m or rel.startswith(m + "/"):
            return m
    return None


def sources():
    out = {}
    for m in ALLOWED:
        d = os.path.join(TOP, m)
        if not os.path.isdir(d):
            continue
        for name in sorted(os.listdir(d)):
            if name.endswith((".c", ".h")):
                out[os.path.relpath(os.path.join(d, name), TOP)] = m
    return out


def unlisted_folders():
    """source folders of the project outside every row of ALLOWED (a row's
    sub-folders are its own, e.g. a public header's): a new module must say
    what it may use"""
    out = []
    for root, dirs, names in os.walk(TOP):
        rel = os.path.relpath(root, TOP)
        dirs[:] = sorted(d for d in dirs if not d.startswith(".") and
                         (rel != "." or d not in NOT_MODULES) and not d.startswith("build"))
        if rel != "." and module_of(rel) is None and any(n.endswith((".c", ".h")) for n in names):
            out.append(rel)
    return out


def resolve(files, by_name, src, inc):
    """the project file an include names: beside the includer first, then by name"""
    here = os.path.normpath(os.path.join(os.path.dirname(src), inc))
    if here in files:
        return here
    cands = by_name.get(os.path.basename(inc), [])
    return cands[0] if len(cands) == 1 else (cands and sorted(cands)[0])


def cycles(graph):
    """Tarjan's strongly connected components of more than one node (or a self loop)"""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph.get(v, ()):
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def object_module(build, obj):
    """the module of an object: the source it was compiled from, as meson
    names it (DIR/TARGET.p/SOURCE.c.o, or with ../ for a source elsewhere)"""
    rel = os.path.relpath(obj, build)
    d = os.path.dirname(os.path.dirname(rel))  # the folder of the target
    src = os.path.basename(rel)[:-2]           # x.c from x.c.o
    if src.startswith("pamhil.c") or "pamhil_idl" in rel:
        return "idl", "idl/pamhil.c (generated)"
    return module_of(d), os.path.join(d, src)


def link_graph(build):
    """(object graph, module graph edges with a symbol each) from nm"""
    objs = []
    for root, _, names in os.walk(build):
        if os.sep + "tests" in root[len(build):] or "meson-" in root:
            continue
        objs += [os.path.join(root, n) for n in names if n.endswith(".o")]
    defs, uses = {}, {}
    for o in objs:
        out = subprocess.run(["nm", "-g", o], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            p = line.split()
            if len(p) == 2 and p[0] == "U":
                uses.setdefault(o, set()).add(p[1])
            elif len(p) == 3 and p[1] in "TDBRVWC" and p[2] != "main":
                defs.setdefault(p[2], []).append(o)
    graph, medges = {}, {}
    for o, syms in uses.items():
        for sym in sorted(syms):
            for d in defs.get(sym, []):
                if d != o:
                    graph.setdefault(o, set()).add(d)
                    ma, mb = object_module(build, o)[0], object_module(build, d)[0]
                    if ma and mb and ma != mb:
                        medges.setdefault((ma, mb), (o, sym))
    return graph, medges


def main():
    dot, build = None, None
    args = sys.argv[1:]
    while args:
        if args[0] == "--dot" and len(args) > 1:
            dot, args = args[1], args[2:]
        elif args[0] == "--build" and len(args) > 1:
            build, args = os.path.abspath(args[1]), args[2:]
        else:
            print(__doc__)
            return 2
    files = sources()
    by_name = {}
    for f in files:
        by_name.setdefault(os.path.basename(f), []).append(f)
    fgraph, mgraph, bad = {}, {m: set() for m in ALLOWED}, []
    for f, m in files.items():
        with open(os.path.join(TOP, f), encoding="utf-8", errors="replace") as fh:
            text = fh.read()
        for inc in INCLUDE.findall(text):
            if inc in GENERATED:
                target, tm = None, GENERATED[inc]
            else:
                target = resolve(files, by_name, f, inc)
                if not target:
                    continue  # not ours (a library's quoted header)
                tm = files[target]
            if target:
                fgraph.setdefault(f, set()).add(target)
            if tm != m:
                mgraph[m].add(tm)
                if tm not in ALLOWED[m]:
                    bad.append("%s includes \"%s\" (%s): %s may include only %s" % (
                        f, inc, tm, m, ", ".join(sorted(ALLOWED[m])) or "itself"))
    for d in unlisted_folders():
        bad.append("%s has C sources but no row in ALLOWED (and docs/architecture.md)" % d)
    for comp in cycles(fgraph):
        bad.append("include cycle between files: " + " -> ".join(comp))
    for comp in cycles(mgraph):
        bad.append("cycle between modules: " + " -> ".join(comp))
    if build:
        ograph, medges = link_graph(build)
        for comp in cycles(ograph):
            bad.append("link cycle between objects: " + " -> ".join(
                object_module(build, o)[1] for o in comp))
        lgraph = {}
        for (ma, mb), (o, sym) in sorted(medges.items()):
            lgraph.setdefault(ma, set()).add(mb)
            if mb not in ALLOWED[ma]:
                bad.append("%s uses %s from %s: %s may link only %s" % (
                    object_module(build, o)[1], sym, mb, ma, ", ".join(sorted(ALLOWED[ma])) or "itself"))
        for comp in cycles(lgraph):
            bad.append("link cycle between modules: " + " -> ".join(comp))
        print("check-layers: link graph of %d objects" % len(set(ograph) | {d for v in ograph.values() for d in v}))
    print("check-layers: %d files in %d modules" % (len(files), len(ALLOWED)))
    for m in ALLOWED:
        print("  %-18s -> %s" % (m, ", ".join(sorted(mgraph[m])) or "-"))
    if dot:
        with open(dot, "w") as fh:
            fh.write("digraph layers {\n  rankdir=BT;\n  node [shape=box];\n")
            for m in ALLOWED:
                for t in sorted(mgraph[m]):
                    fh.write('  "%s" -> "%s";\n' % (m, t))
            fh.write("}\n")
    for b in bad:
        print("FAIL: " + b)
    print("check-layers: %s" % ("%d violations" % len(bad) if bad else "no cycle, every include allowed"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
