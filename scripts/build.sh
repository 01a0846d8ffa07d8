#!/bin/bash
# Configure (once) and build pamhil into ./build (or $PAMHIL_BUILD).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build=${PAMHIL_BUILD:-$top/build}
if [ ! -f "$build/build.ninja" ]; then
	meson setup "$build" "$top"
fi
meson compile -C "$build"
