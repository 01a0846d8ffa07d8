#!/bin/bash
# tests/fuzz/fuzz.sh - build and run pamhil's libFuzzer targets (docs/fuzzing.md).
#
#   fuzz.sh build [TARGET...]          compile with clang (-fsanitize=fuzzer,address,undefined)
#   fuzz.sh run TARGET SECONDS [ARGS]  fuzz; ARGS go to libFuzzer (-jobs=2: two at once)
#   fuzz.sh smoke                      every target for PAMHIL_FUZZ_SMOKE_S (25) s; non-zero on
#                                      a crash, leak, timeout or broken invariant; 77 without clang
#   fuzz.sh replay TARGET FILE...      run inputs once (a crash, a corpus file)
#   fuzz.sh minimize TARGET CRASH      shrink a crashing input (writes CRASH.min)
#   fuzz.sh cmin TARGET                seeds + working corpus -> a minimal set (to review)
#   fuzz.sh dict                       rewrite fuzz_config.dict from pamhild --describe-config
#
# Meson cannot mix compilers in one build, so this script compiles each target
# straight from the sources it tests (lists below) with clang. The IDL header
# is generated here with idlc, so a clean clone needs nothing else. Output goes
# to PAMHIL_FUZZ_OUT (default build-fuzz/tests/fuzz): binaries, the working
# corpus (work/TARGET/corpus), crashes (work/TARGET/artifacts/crash-*), logs.
set -uo pipefail

here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
out=${PAMHIL_FUZZ_OUT:-$top/build-fuzz/tests/fuzz}
targets=(fuzz_config fuzz_validate fuzz_can fuzz_case)

die() { echo "fuzz.sh: $*" >&2; exit 1; }

# ---- what each target is made of (paths relative to the top) ----
# the libraries whole (every .c of their folder), so a new file cannot be missed
plant_src=($(cd "$top" && echo plant/*.c))
safety_src=($(cd "$top" && echo safety/*.c))
can_src=($(cd "$top" && echo server/can/*.c))
core_src=($(cd "$top" && echo server/core/*.c))
rig_src=($(cd "$top" && echo server/rig/*.c))
config_src=($(cd "$top" && echo server/config/*.c))
# the contract library: its sources and the tables idl/gen_types.py makes (as meson does)
contract_src=(idl/pamhil_names.c idl/pamhil_text.c idl/pamhil_recording.c idl/pamhil_recording_read.c
	@IDL@/pamhil_types.c)
safety_src+=(@IDL@/safety_names_gen.c)

src_fuzz_config=(tests/fuzz/fuzz_config.c server/pamhild/config.c server/pamhild/backends.c
	"${config_src[@]}" "${core_src[@]}" "${rig_src[@]}" "${plant_src[@]}" "${safety_src[@]}"
	"${can_src[@]}")
libs_fuzz_config="inih gsl"
extra_fuzz_config="-lsundials_arkode -lsundials_cvode -lsundials_nvecserial -lsundials_sunmatrixdense -lsundials_sunlinsoldense"

src_fuzz_validate=(tests/fuzz/fuzz_validate.c server/pamhild/validate.c server/pamhild/record_name.c idl/pamhil_topics.c @IDL@/pamhil.c
	"${contract_src[@]}")
libs_fuzz_validate="CycloneDDS"
extra_fuzz_validate=""

src_fuzz_can=(tests/fuzz/fuzz_can.c "${can_src[@]}")
libs_fuzz_can=""
extra_fuzz_can=""

# pamhil-test's case-file modules by name: the folder also holds the program's
# main and its DDS, report and plot parts
case_src=(server/pamhil-test/case.c server/pamhil-test/yaml_tree.c server/pamhil-test/yaml_get.c
	server/pamhil-test/case_yaml.c server/pamhil-test/case_yaml_timeline.c
	server/pamhil-test/case_yaml_sweep.c server/pamhil-test/case_yaml_expect.c
	server/pamhil-test/case_sweep.c)
src_fuzz_case=(tests/fuzz/fuzz_case.c "${case_src[@]}" "${contract_src[@]}" "${config_src[@]}"
	"${plant_src[@]}" "${safety_src[@]}" "${can_src[@]}")
libs_fuzz_case="libfyaml gsl CycloneDDS"
extra_fuzz_case="$extra_fuzz_config"

incs=(-I"$top/tests/fuzz" -I"$top/server/pamhild" -I"$top/server/core" -I"$top/server/rig" -I"$top/server/config" -I"$top/idl" -I"$top/server/can" -I"$top/plant" -I"$top/safety" -I"$top/server/pamhil-test")

# libFuzzer's defaults exit 77 (= skipped for meson) on a crash and 70 on a timeout
fuzz_opts=(-error_exitcode=1 -timeout_exitcode=1 -timeout=10 -rss_limit_mb=2048
	-print_final_stats=1)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

find_cc() {
	if [ -n "${PAMHIL_FUZZ_CC:-}" ]; then
		echo "$PAMHIL_FUZZ_CC"
		return
	fi
	for c in clang-14 clang; do
		if command -v "$c" >/dev/null 2>&1; then
			command -v "$c"
			return
		fi
	done
}

# 0 if clang can link a libFuzzer + ASan + UBSan program, else says why.
check_toolchain() {
	cc=$(find_cc)
	if [ -z "$cc" ]; then
		echo "fuzz.sh: no clang found (apt install clang-14 libclang-rt-14-dev)" >&2
		return 1
	fi
	mkdir -p "$out" || return 1
	local probe="$out/.probe"
	if ! printf '%s\n' '#include <stddef.h>' '#include <stdint.h>' \
		'int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n);' \
		'int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }' |
		"$cc" -x c -fsanitize=fuzzer,address,undefined -o "$probe" - 2>"$probe.log"; then
		echo "fuzz.sh: $cc cannot link a libFuzzer program (libclang-rt-14-dev missing?):" >&2
		sed 's/^/  /' "$probe.log" | head -5 >&2
		return 1
	fi
	rm -f "$probe" "$probe.log"
	command -v idlc >/dev/null 2>&1 || { echo "fuzz.sh: idlc (cyclonedds-tools) not found" >&2; return 1; }
	command -v pkg-config >/dev/null 2>&1 || { echo "fuzz.sh: pkg-config not found" >&2; return 1; }
	return 0
}

gen_idl() {
	local d="$out/idl"
	if [ ! -f "$d/pamhil.h" ] || [ "$top/idl/pamhil.idl" -nt "$d/pamhil.h" ]; then
		mkdir -p "$d" && idlc -Wno-implicit-extensibility -o "$d" "$top/idl/pamhil.idl" ||
			die "idlc failed"
	fi
	local g
	for g in types:pamhil_types.c safety:safety_names_gen.c; do
		if [ ! -f "$d/${g#*:}" ] || [ "$top/idl/pamhil.idl" -nt "$d/${g#*:}" ] ||
			[ "$top/idl/gen_types.py" -nt "$d/${g#*:}" ]; then
			/usr/bin/python3 "$top/idl/gen_types.py" "${g%%:*}" "$top/idl/pamhil.idl" "$d/${g#*:}" ||
				die "idl/gen_types.py ${g%%:*} failed"
		fi
	done
}

is_target() {
	local t
	for t in "${targets[@]}"; do [ "$t" = "$1" ] && return 0; done
	return 1
}

build_one() {
	local t=$1 srcv="src_$1[@]" libsv="libs_$1" extrav="extra_$1"
	local srcs=() s
	for s in "${!srcv}"; do
		case $s in
		@IDL@/*) srcs+=("$out/idl/${s#@IDL@/}") ;;
		*) srcs+=("$top/$s") ;;
		esac
	done
	local bin="$out/$t" newest=0
	# rebuild when a source, a header next to one, or this script is newer
	if [ -x "$bin" ]; then
		newest=1
		for s in "${srcs[@]}" "$top"/tests/fuzz/*.h "$top"/server/*/*.h "$top"/idl/*.h \
			"$top"/plant/*.h "$top"/safety/*.h "$out/idl/pamhil.h" "$here/fuzz.sh"; do
			if [ "$s" -nt "$bin" ]; then newest=0; break; fi
		done
	fi
	[ "$newest" = 1 ] && return 0
	local pc_cflags="" pc_libs=""
	if [ -n "${!libsv}" ]; then
		pc_cflags=$(pkg-config --cflags ${!libsv}) || die "pkg-config ${!libsv}"
		pc_libs=$(pkg-config --libs ${!libsv}) || die "pkg-config ${!libsv}"
	fi
	echo "fuzz.sh: building $t"
	# shellcheck disable=SC2086
	"$cc" -std=gnu17 -D_GNU_SOURCE -g -O1 -fno-omit-frame-pointer \
		-fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
		-Wall -Wextra -Werror -Wno-unused-parameter -Wno-missing-field-initializers \
		"${incs[@]}" -I"$out/idl" $pc_cflags \
		-o "$bin.tmp" "${srcs[@]}" $pc_libs ${!extrav} -lm 2>"$out/$t.build.log" || {
		cat "$out/$t.build.log" >&2
		die "building $t failed"
	}
	mv "$bin.tmp" "$bin"
}

cmd_build() {
	check_toolchain || exit 1
	gen_idl
	local list=("$@") t pids=() rc=0
	[ ${#list[@]} -eq 0 ] && list=("${targets[@]}")
	for t in "${list[@]}"; do is_target "$t" || die "unknown target '$t' (${targets[*]})"; done
	# the machine has two cores: two compilers at a time
	for t in "${list[@]}"; do
		build_one "$t" &
		pids+=($!)
		if [ ${#pids[@]} -ge 2 ]; then wait "${pids[0]}" || rc=1; pids=("${pids[@]:1}"); fi
	done
	for p in "${pids[@]}"; do wait "$p" || rc=1; done
	return $rc
}

dict_args() {
	[ -f "$here/$1.dict" ] && echo "-dict=$here/$1.dict"
}

# run TARGET SECONDS WORKDIR [libFuzzer args]: the working corpus first (new
# inputs go there), the seeds second (read only).
run_target() {
	local t=$1 secs=$2 work=$3
	shift 3
	mkdir -p "$work/corpus" "$work/artifacts" || return 1
	# shellcheck disable=SC2046
	(cd "$work" && "$out/$t" "${fuzz_opts[@]}" $(dict_args "$t") -max_total_time="$secs" \
		-artifact_prefix="$work/artifacts/" "$@" "$work/corpus" "$here/corpus/$t")
}

cmd_run() {
	[ $# -ge 2 ] || die "usage: fuzz.sh run TARGET SECONDS [libFuzzer args]"
	local t=$1 secs=$2
	shift 2
	is_target "$t" || die "unknown target '$t' (${targets[*]})"
	cmd_build "$t" || exit 1
	# libFuzzer runs -jobs=N on N/2... of the cores (one worker on two): N jobs
	# in parallel unless -workers says otherwise
	local a jobs="" workers=""
	for a in "$@"; do
		case $a in
		-jobs=*) jobs=${a#-jobs=} ;;
		-workers=*) workers=$a ;;
		esac
	done
	local extra=()
	if [ -n "$jobs" ] && [ -z "$workers" ]; then extra=(-workers="$jobs"); fi
	echo "fuzz.sh: $t for $secs s; corpus $out/work/$t/corpus, crashes $out/work/$t/artifacts/"
	[ -n "$jobs" ] && echo "fuzz.sh: $jobs jobs, logs in $out/work/$t/fuzz-*.log"
	run_target "$t" "$secs" "$out/work/$t" "${extra[@]}" "$@"
}

cmd_smoke() {
	if [ "${PAMHIL_FUZZ:-auto}" = disabled ]; then
		echo "fuzz.sh smoke: skipped (meson option fuzz=disabled)"
		exit 77
	fi
	if ! check_toolchain; then
		if [ "${PAMHIL_FUZZ:-auto}" = enabled ]; then
			echo "fuzz.sh smoke: the fuzz option is enabled but the toolchain is missing" >&2
			exit 1
		fi
		echo "fuzz.sh smoke: skipped (no clang with the libFuzzer runtime)"
		exit 77
	fi
	cmd_build || exit 1
	local secs=${PAMHIL_FUZZ_SMOKE_S:-25} t rc=0 failed=()
	for t in "${targets[@]}"; do
		local work="$out/smoke/$t"
		rm -rf "$work"
		echo "=== $t: ${secs} s from the seed corpus ==="
		if run_target "$t" "$secs" "$work" >"$out/smoke-$t.log" 2>&1; then
			grep -E '^#[0-9]+.*DONE|stat::number_of_executed_units|stat::average_exec_per_sec|cov:' \
				"$out/smoke-$t.log" | tail -n 3
		else
			rc=1
			failed+=("$t")
			tail -n 60 "$out/smoke-$t.log"
			ls "$work/artifacts/" 2>/dev/null | sed "s|^|  crash input: $work/artifacts/|"
		fi
	done
	if [ $rc -ne 0 ]; then
		echo "fuzz.sh smoke: FAILED: ${failed[*]} (replay: tests/fuzz/fuzz.sh replay TARGET FILE)"
	else
		echo "fuzz.sh smoke: ${#targets[@]} targets, no crash, leak or timeout"
	fi
	exit $rc
}

cmd_replay() {
	[ $# -ge 2 ] || die "usage: fuzz.sh replay TARGET FILE..."
	local t=$1
	shift
	is_target "$t" || die "unknown target '$t'"
	cmd_build "$t" || exit 1
	"$out/$t" "${fuzz_opts[@]}" "$@"
}

cmd_minimize() {
	[ $# -eq 2 ] || die "usage: fuzz.sh minimize TARGET CRASH_FILE"
	local t=$1 crash=$2
	is_target "$t" || die "unknown target '$t'"
	cmd_build "$t" || exit 1
	"$out/$t" -minimize_crash=1 -max_total_time=60 -exact_artifact_path="$crash.min" "$crash"
	echo "fuzz.sh: minimized input in $crash.min"
}

cmd_cmin() {
	[ $# -eq 1 ] || die "usage: fuzz.sh cmin TARGET"
	local t=$1 new="$out/cmin/$1"
	is_target "$t" || die "unknown target '$t'"
	cmd_build "$t" || exit 1
	rm -rf "$new" && mkdir -p "$new"
	"$out/$t" -merge=1 "$new" "$here/corpus/$t" "$out/work/$t/corpus" || exit 1
	echo "fuzz.sh: minimal corpus in $new ($(ls "$new" | wc -l) files); review, then copy into tests/fuzz/corpus/$t"
}

cmd_dict() {
	local pamhild=${PAMHIL_PAMHILD:-$top/build/server/pamhild/pamhild}
	[ -x "$pamhild" ] || die "no $pamhild (PAMHIL_PAMHILD=path/to/pamhild)"
	{
		echo "# fuzz_config.dict - libFuzzer dictionary of fuzz_config: INI syntax, the sections and"
		echo "# every key of pamhild --describe-config (regenerate: tests/fuzz/fuzz.sh dict)."
		for w in '[' ']' '=' ';' '#' '\x0A' '[server]' '[rt]' '[dds]' '[log]' '[plant]' '[safety]' \
			'[can]' 'true' 'false' 'auto' 'nan' 'inf' '-1' '0x' '1e308' 'sim' 'lockstep' 'rig' \
			'catch-up' 'skip' '--set=' '--rate=' '--mode=' '--can=' '--require-rt' \
			'damper,hold' 'prop:' 'DMSP-20' 'lever' 'arm' 'absolute' 'kPa' 'mm' 'all'; do
			printf '"%s"\n' "$w"
		done
		"$pamhild" --describe-config | awk '
			/^\[plant\]/ {sec="plant"; next} /^\[safety\]/ {sec="safety"; next}
			/^\[can\]/ {sec="can"; next}
			sec=="" && NF>1 && $1!="section" {print $2}
			sec=="plant" && NF>1 && $1!="name" && $1!="Defaults" {print $1}
			sec=="safety" && NF>1 && $1!="#" {print $1}
			sec=="can" && NF>1 && $1!="[can]" {print $1}' | sort -u | sed 's/.*/"&"/'
	} >"$here/fuzz_config.dict"
	echo "fuzz.sh: wrote $here/fuzz_config.dict ($(grep -c '^"' "$here/fuzz_config.dict") entries)"
}

cmd=${1:-}
[ $# -gt 0 ] && shift
case $cmd in
build) cmd_build "$@" ;;
run) cmd_run "$@" ;;
smoke) cmd_smoke ;;
replay) cmd_replay "$@" ;;
minimize) cmd_minimize "$@" ;;
cmin) cmd_cmin "$@" ;;
dict) cmd_dict ;;
*) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac
