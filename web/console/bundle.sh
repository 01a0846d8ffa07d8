#!/bin/bash
# bundle.sh SRC OUT: the web console's files and uPlot (npm, from
# web/console/package-lock.json; never a CDN) into OUT, the directory
# pamhil-bridge serves. Runs npm ci in SRC when uPlot is not installed
# (scripts/install-deps.sh does it beforehand).
set -euo pipefail
src=$1 out=$2
uplot=$src/node_modules/uplot/dist
if [ ! -f "$uplot/uPlot.iife.min.js" ]; then
	echo "bundle.sh: uPlot missing: npm ci in $src" >&2
	(cd "$src" && npm ci --no-audit --no-fund >&2) || true
fi
mkdir -p "$out"
cp "$src/index.html" "$src/console.js" "$src/console.css" "$out/"
if [ -f "$uplot/uPlot.iife.min.js" ]; then
	cp "$uplot/uPlot.iife.min.js" "$uplot/uPlot.min.css" "$out/"
else
	# the npm registry unreachable: the build goes on, the console says why
	echo "bundle.sh: WARNING: uPlot could not be installed (npm ci failed): the console has no plots" >&2
	echo 'document.addEventListener("DOMContentLoaded",function(){document.body.insertAdjacentHTML("afterbegin","<p style=\"color:red\">uPlot is not installed (npm ci in web/console failed when this was built): no plots</p>")});var uPlot=null;/* PAMHIL_UPLOT_MISSING */' >"$out/uPlot.iife.min.js"
	: >"$out/uPlot.min.css"
fi
