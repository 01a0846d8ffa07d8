# rig_common.sh (guest, sourced) - what the pamhild rig-mode guest scripts
# share: the rig rate measured for this guest, one INI file for pamhild and
# pamrig-emu, starting and stopping them, PASS/FAIL bookkeeping and number
# extraction from the JSON pamctl and pamsim print. qemu-run.sh copies it to
# /etc/pamhil/rig_common.sh (and guest_common.sh beside it).
#
# The guest is one machine with one clock: every time compared here is the
# guest's CLOCK_MONOTONIC (pamrig-emu's log, pamhild's PlantState.t_mono_ns).
# TCG stalls of tens of ms happen, so bounds are generous.
. /etc/pamhil/guest_common.sh

RC=0
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; RC=1; }

# ---- the rig rate, measured in this guest (rig_rate_choose)
# How fast a TCG guest runs depends on the host's processor and on what else
# runs there: pamhild's compute p50 at 500 Hz was 250-430 us on an AMD EPYC
# and 986 us on an Intel Xeon at 2.0 GHz, where the rig scenario at 500 Hz
# never completed. pamhild's RT thread and the node run SCHED_FIFO and take
# what they need; the DDS side (pamhild's publisher, the pamctl controller)
# gets what is left and falls seconds behind when that is too little. Every
# period costs CAN frames, wake-ups and a PlantState over DDS; the plant
# costs the same per second at any rate up to 1 kHz (steps of at most 1 ms),
# so a lower rate leaves more to the DDS side. The lift-lower figures of
# pamsim differ by < 0.01 % between 100 and 1000 Hz, and the tests compare
# against pamsim at the rate chosen.
RIG_RATES=${RIG_RATES:-500 250 100}
RIG_CAL_S=${RIG_CAL_S:-1}
set_rig_rate() { RIG_RATE=$1; RIG_PERIOD_MS=$(awk -v r="$1" 'BEGIN { print 1000 / r }'); }
RIG_RATE_GIVEN=${RIG_RATE:+1}
set_rig_rate ${RIG_RATE:-500}

# rig_rate_choose - set RIG_RATE: the first of RIG_RATES (highest first) at
# which this guest keeps up. Each candidate: a fresh node and pamhild alone
# (no DDS client) for RIG_CAL_S s; kept up = pamhild ran >= 90 % of its
# periods (the others skipped after overruns) with its compute p50 <= 25 %
# of the period, which leaves the DDS side most of the guest. None kept up:
# the lowest. RIG_RATE given in the environment: that rate, not measured.
rig_rate_choose() {
  if [ -n "$RIG_RATE_GIVEN" ]; then echo "rig rate: $RIG_RATE Hz (given)"; return; fi
  ok=1 t0=$(uptime_s)
  for r in $RIG_RATES; do
    set_rig_rate $r
    write_rig_ini
    start_emu /tmp/cal_emu.log
    pamhild --config $RIG_INI --duration $RIG_CAL_S > /tmp/cal_hild.log 2>&1
    stop_emu
    set -- $(sed -n 's/.*: \([0-9]*\) periods, [0-9]* overruns (\([0-9]*\) periods skipped), wake latency p50 \([0-9.]*\) .*compute p50 \([0-9.]*\) .*/\1 \2 \3 \4/p' /tmp/cal_hild.log)
    if [ $# != 4 ]; then
      echo "rig rate $r Hz: pamhild gave no summary:"; cat /tmp/cal_hild.log; continue
    fi
    verdict=$(awk -v p=$1 -v k=$2 -v w=$3 -v c=$4 -v t=$RIG_PERIOD_MS -v r=$r 'BEGIN {
      run = p / (p + k); load = c / (1e3 * t)
      printf "rig rate %d Hz: pamhild ran %d of %d periods (%.0f %%), compute p50 %.0f us = %.0f %% of the period, wake p50 %.0f us: %s\n",
        r, p, p + k, 100 * run, c, 100 * load, w, (run >= 0.9 && load <= 0.25) ? "kept up" : "too slow"
      exit !(run >= 0.9 && load <= 0.25) }')
    ok=$?
    echo "$verdict"
    [ $ok = 0 ] && break
  done
  [ $ok = 0 ] || echo "rig rate: no rate kept up, running at the lowest"
  echo "rig rate: $RIG_RATE Hz (period $RIG_PERIOD_MS ms; measured in $(awk -v a=$t0 '{ printf "%.1f", $1 - a }' /proc/uptime) s)"
}
RIG_INI=/tmp/rig.ini
# pdo_stale_syncs of the rig tests: a sample this many SYNCs old is still
# flagged measured (a starved guest answers tens of periods late)
RIG_PDO_STALE_SYNCS=200
# heartbeat_timeout_ms of the rig tests: a host that starves the guest (a
# busy machine, qemu at a low priority) stalls a vCPU for hundreds of ms
RIG_HB_TIMEOUT_MS=1500
# write_rig_ini [extra INI lines...] - [server] rig mode on vcan0, the [can]
# keys both programs read, and the [safety] margins a TCG guest needs
write_rig_ini() {
  cat > $RIG_INI <<INI
[server]
mode = rig
rate_hz = $RIG_RATE
[dds]
; the CAN path inside the guest: rig mode runs open (docs/security.md)
insecure = true
[can]
iface = vcan0
node_id = 5
; pamrig-emu steps its plant one period per SYNC whatever the wall clock
; does: differentiate on that time base (docs/can.md, "Velocity")
velocity_period_ms = $RIG_PERIOD_MS
; TCG: the node may answer tens of ms late and heartbeats come late
pdo_stale_syncs = $RIG_PDO_STALE_SYNCS
heartbeat_timeout_ms = $RIG_HB_TIMEOUT_MS
[safety]
; the controller streams at 200 Hz, but a TCG guest on a busy host runs at a
; third of real time with stalls of 0.2 s, and pamctl at normal priority
; beside two SCHED_FIFO programs may wait seconds: no false watchdog trips
watchdog_timeout_s = 5
; the residual monitor compares each sample with the twin of the same
; period: a node that answers periods late (a vCPU the host starved for tens
; of ms) trips it at peak speed, whatever the CAN path does. Off here: the
; host tests (rig_core) check it, rig_lift_lower checks the residual aligned
; on the node's lag
residual_enabled = false
INI
  for l in "$@"; do echo "$l" >> $RIG_INI; done
}

# start_emu LOG [pamrig-emu options...] - a fresh node (at rest, booting),
# SCHED_FIFO above pamhild: a real node answers SYNC whatever the master's
# machine is doing. Pinned to EMU_CPU (default 0, the core of pamhild's DDS
# threads, which it preempts; on pamhild's RT core 1 it would stretch every
# period: most periods overran in the guest). A TCG vCPU that the busy host
# deschedules still makes the node answer late now and then.
# Faults from the fifo /tmp/emu.in. Sets EMU_PID.
start_emu() {
  log=$1; shift
  [ -p /tmp/emu.in ] || mkfifo /tmp/emu.in
  taskset -c ${EMU_CPU:-0} pamrig-emu --config $RIG_INI --period-ms $RIG_PERIOD_MS \
    --rt ${EMU_PRIO:-90} --log "$log" "$@" < /tmp/emu.in &
  EMU_PID=$!
  exec 7> /tmp/emu.in # keep the fifo open: the emulator sees no EOF
}
# emu_fault TEXT - one fault line to the emulator, at once
emu_fault() { echo "$*" >&7; }

# start_hild LOG [pamhild options...] - pamhild in rig mode; sets HILD_PID.
# Says whether it got SCHED_FIFO (it runs anyway if not).
start_hild() {
  log=$1; shift
  pamhild --config $RIG_INI "$@" > "$log" 2>&1 &
  HILD_PID=$!
  wait_until 60 hild_up "$log"
  if grep -q 'RT thread: SCHED_FIFO' "$log"; then echo "note: pamhild runs SCHED_FIFO in the guest"
  else echo "note: pamhild has no SCHED_FIFO in the guest, running anyway: $(grep -m1 'SCHED_FIFO' "$log")"; fi
  grep -q 'serving rig' "$log" || { fail "pamhild did not start"; cat "$log"; }
}

# hild_up LOG - pamhild serves, or has exited (then it never will)
hild_up() { grep -q 'serving rig' "$1" || ! kill -0 $HILD_PID 2>/dev/null; }

# stop PID... - SIGTERM and wait
stop() { for p in "$@"; do kill $p 2>/dev/null; wait $p 2>/dev/null; done; }
stop_emu() { exec 7>&-; stop $EMU_PID; }

# jnum FILE KEY - a number of a flat JSON object ("key": value)
jnum() { sed -n "s/.*\"$2\": *\([-0-9.eE+]*\).*/\1/p" "$1" | head -1; }
# jstr FILE KEY - a string of a JSON object (first occurrence)
jstr() { sed -n "s/.*\"$2\": *\"\([^\"]*\)\".*/\1/p" "$1" | head -1; }

# within WHAT GOT WANT REL - |GOT - WANT| <= REL |WANT|
within() {
  if awk -v g="$2" -v w="$3" -v r="$4" 'BEGIN { d = g - w; if (d < 0) d = -d; a = w < 0 ? -w : w;
      exit !(g != "" && d <= r * a) }'; then
    pass "$1: $2 vs $3 ($(awk -v g="$2" -v w="$3" 'BEGIN { printf "%+.2f %%", 100 * (g - w) / w }'))"
  else fail "$1: $2 vs $3: not within $(awk -v r="$4" 'BEGIN { print 100 * r }') %"; fi
}

# emu_ns LOG PATTERN [AFTER_NS] - guest monotonic ns of the first log line
# matching PATTERN (awk regex) after AFTER_NS (default 0)
emu_ns() {
  awk -v p="$2" -v a="${3:-0}" '$1 == "EMU" && $2 > a && $0 ~ p { print $2; exit }' "$1"
}

# pctl FILE P - the P-quantile (0..1) of the numbers in FILE, one per line
pctl() { sort -g "$1" | awk -v p="$2" '{ v[NR] = $1 } END { i = int(p * NR + 0.5); if (i < 1) i = 1; if (i > NR) i = NR; print v[i] }'; }
