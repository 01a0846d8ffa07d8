#!/bin/bash
# Install the Debian 12 packages of scripts/packages.txt that are missing.
# Idempotent: does nothing (and needs no network) when all are present.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
mapfile -t want < <(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' "$here/packages.txt")
missing=()
for p in "${want[@]}"; do
	dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed' || missing+=("$p")
done
# npm packages from the committed locks: the web console's uPlot and the
# test clients (tests/js); npm ci only when node_modules is missing
npm_locks() {
	command -v npm >/dev/null || { echo "install-deps: npm missing: no web console, no tests/js"; return 0; }
	for d in "$here/../web/console" "$here/../tests/js"; do
		[ -f "$d/package-lock.json" ] || continue
		[ -d "$d/node_modules" ] && [ "$d/node_modules/.package-lock.json" -nt "$d/package-lock.json" ] && continue
		echo "install-deps: npm ci in ${d#$here/../}"
		# not fatal: without the registry the build and the demo still work; the
		# tests that need these packages say so and skip (exit 77)
		(cd "$d" && npm ci --no-audit --no-fund --loglevel=error >/dev/null) ||
			echo "install-deps: WARNING: npm ci in ${d#$here/../} failed (npm registry unreachable?): no web console plots, the npm-client tests skip"
	done
}
# Node.js and npm for npm_locks: Debian's (nodejs 18, npm 9) unless the
# machine already has a node with its npm (e.g. NodeSource's, which bundles
# npm and conflicts with Debian's npm package)
ensure_npm() {
	command -v npm >/dev/null && return 0
	echo "install-deps: installing nodejs npm (Debian's)"
	"${sudo_cmd[@]}" apt-get update -qq
	"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
}
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
if [ ${#missing[@]} -eq 0 ]; then
	echo "install-deps: all ${#want[@]} packages present"
	ensure_npm
	npm_locks
	exit $?
fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
ensure_npm
npm_locks
