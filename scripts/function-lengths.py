#!/usr/bin/env python3
"""function-lengths.py - the longest C functions and the largest files of the
production tree (plant, safety, idl, server, examples), for the design
review: `scripts/function-lengths.py [-n N] [DIR...]`.

A function is counted from the line of its name to its closing brace, found
by brace matching outside comments, strings and character literals; good
enough for this tree's one-function-per-definition style.
"""
import argparse
import os
import re
import sys

ROOTS = ["plant", "safety", "idl", "server", "examples"]
NAME = re.compile(r"^[A-Za-z_][\w \*\(\),\[\]]*?\b([A-Za-z_]\w*)\s*\([^;]*$")


def strip(text):
    """the text with comments, strings and char literals blanked (newlines kept)"""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j])); i = j
        elif text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i)); i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (j - i - 1) + c); i = j + 1
        else:
            out.append(c); i += 1
    return "".join(out)


def functions(path):
    lines = strip(open(path, errors="replace").read()).split("\n")
    depth, start, name = 0, None, None
    for k, line in enumerate(lines):
        if depth == 0 and start is None:
            m = NAME.match(line)
            if m and not line.startswith(("#", "typedef", "struct", "enum", "union", "static const", "const")):
                name, sig = m.group(1), k
        for ch in line:
            if ch == "{":
                if depth == 0 and name is not None and k - sig < 6:
                    start = sig
                depth += 1
            elif ch == "}":
                depth -= 1
                if depth == 0 and start is not None:
                    yield name, start + 1, k - start + 1
                    start, name = None, None
        if depth == 0 and line.strip().endswith(";"):
            name = None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-n", type=int, default=5)
    ap.add_argument("dirs", nargs="*", default=ROOTS)
    a = ap.parse_args()
    funcs, files = [], []
    for d in a.dirs:
        for root, _, names in os.walk(d):
            for f in names:
                if f.endswith((".c", ".h")):
                    p = os.path.join(root, f)
                    files.append((sum(1 for _ in open(p, errors="replace")), p))
                    if f.endswith(".c"):
                        funcs += [(n, p, line, name) for name, line, n in functions(p)]
    print("longest functions (lines):")
    for n, p, line, name in sorted(funcs, reverse=True)[:a.n]:
        print(f"  {n:5d}  {name}  {p}:{line}")
    print("largest files (lines):")
    for n, p in sorted(files, reverse=True)[:a.n]:
        print(f"  {n:5d}  {p}")


if __name__ == "__main__":
    sys.exit(main())
