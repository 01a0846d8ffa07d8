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
# the tests' npm packages (tests/js: readers and clients no one here wrote),
# exactly as the committed lock says; again only when the lock changed
npm_deps() {
	local js="$here/../tests/js"
	[ -f "$js/package-lock.json" ] || return 0
	if ! command -v npm >/dev/null; then
		echo "install-deps: no npm: the tests in tests/js will be skipped"
		return 0
	fi
	if [ -f "$js/node_modules/.package-lock.json" ] &&
	   [ "$js/node_modules/.package-lock.json" -nt "$js/package-lock.json" ]; then
		echo "install-deps: tests/js npm packages present"
		return 0
	fi
	echo "install-deps: npm ci in tests/js"
	(cd "$js" && npm ci --no-audit --no-fund --loglevel=error)
}

if [ ${#missing[@]} -eq 0 ]; then
	echo "install-deps: all ${#want[@]} packages present"
	npm_deps
	exit 0
fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
npm_deps
