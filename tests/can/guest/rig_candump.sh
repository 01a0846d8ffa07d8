# rig_candump.sh (guest) - candump of a pamhild rig-mode run on vcan0 (a
# fresh pamrig-emu node 5, a pamctl controller: FILL, EXHAUST, HOLD) must show
# the frames of docs/can.md with their ids and lengths and nothing else: the
# node's boot-up, pamhild's NMT start, then per period RPDO1 + RPDO2 + SYNC
# from pamhild and TPDO1 + TPDO2 from the node answering each SYNC, and the
# node's heartbeat every heartbeat_period_ms.
. /etc/pamhil/rig_common.sh
command -v candump >/dev/null || { echo "SKIP: no candump (can-utils) in the guest"; exit 77; }

# three pamctl runs one after the other: the gaps between them (DDS
# discovery takes seconds in a slow guest) are no controller fault here
rig_rate_choose
write_rig_ini "watchdog_enabled = false"
# every frame, error frames too (there must be none), with kernel timestamps
# (8 MiB of socket buffer: candump runs at normal priority beside SCHED_FIFO
# pamhild and node and would drop frames; -d reports drops)
candump -L -d -r 8388608 vcan0,0:0,#FFFFFFFF > /tmp/dump.raw 2> /tmp/dump.err &
dump=$!
# listening before the node boots (its boot-up is its first frame): a marker
# frame written proves it; another one after the run proves that every frame
# is in the file before candump is stopped (guest_common.sh)
wait_dump_mark vcan0 /tmp/dump.raw 01 || fail "candump wrote nothing"
start_emu /tmp/emu.log
start_hild /tmp/hild.log
# the controller: each phase streams its valve mode until the frames it must
# cause are on the bus (a slow guest skips periods, so its plant time runs
# behind the wall clock: a fixed --for would not always reach the lift)
LIFT_TPDO2='285#[0-9A-F]{2}[2-6][0-9A-F]{3}[0-7][0-9A-F]' # 0.26..0.9 MPa gauge, x > 0
dump_after() { tail -n +$(($1 + 1)) /tmp/dump.raw | grep -qE " vcan0 $2\$"; }
# phase MODE FRAME... - pamctl valve MODE --repeat 200 until each FRAME
# (grep -E) has come after the phase began
phase() {
  mode=$1; shift
  n0=$(wc -l < /tmp/dump.raw)
  pamctl --timeout 30s valve $mode --repeat 200 >> /tmp/ctl.out 2>&1 &
  ctl=$!
  for f in "$@"; do
    wait_until_slow 120 dump_after $n0 "$f" || { fail "valve $mode: no $f on the bus"; break; }
  done
  stop $ctl || fail "pamctl valve $mode: $(tail -2 /tmp/ctl.out)"
}
phase fill '205#01' '185#00' "$LIFT_TPDO2" # off the lower stop, lifting
phase exhaust '205#02' '185#01'            # back on the stop
phase hold '205#00'
stop $HILD_PID
stop_emu
wait_dump_mark vcan0 /tmp/dump.raw 02 || fail "candump fell behind"
stop $dump
drop_marks /tmp/dump.raw | grep -v DROPCOUNT > /tmp/dump.log
D=/tmp/dump.log
drops=$(cat /tmp/dump.raw /tmp/dump.err | grep -c DROPCOUNT)
[ "$drops" = 0 ] && pass "candump dropped no frame" || fail "candump dropped frames: $(grep -h DROPCOUNT /tmp/dump.raw /tmp/dump.err | tail -1)"
echo "--- $(wc -l < $D) frames; the first 16:"; head -16 $D
echo "--- 12 frames from the lift:"; grep -n ' 205#01$' $D | sed -n '200p' | cut -d: -f1 |
  while read n; do sed -n "$((n - 2)),$((n + 9))p" $D; done

# the frames of docs/can.md (node 5): id -> data length in bytes
awk '{ split($3, f, "#"); id = f[1]; len = length(f[2]) / 2
       want["000"] = 2; want["080"] = 0; want["185"] = 1; want["205"] = 1
       want["285"] = 4; want["305"] = 2; want["705"] = 1
       n[id]++
       if (!(id in want) || len != want[id]) { bad++; if (bad <= 5) print "unexpected frame: " $0 } }
     END { for (i in n) printf "%s x %d\n", i, n[i] | "sort"; close("sort"); exit bad > 0 }' $D \
  && pass "only the frames of docs/can.md, each with its length (NMT 2, SYNC 0, TPDO1 1, RPDO1 1, TPDO2 4, RPDO2 2, heartbeat 1)" \
  || fail "frames with ids or lengths docs/can.md does not describe (or error frames)"

expect() { # pattern (grep -E on the frame), what
  c=$(grep -cE " vcan0 $1\$" $D)
  [ "$c" -gt 0 ] && pass "$2: $c x $(grep -m1 -E " vcan0 $1\$" $D | cut -d' ' -f3)" || fail "$2: no frame $1"
}
expect '705#00' "boot-up (heartbeat 0x700+n, state 0x00)"
expect '705#7F' "heartbeat pre-operational"
expect '000#0105' "NMT start node 5 (pamhild)"
expect '705#05' "heartbeat operational"
expect '080#' "SYNC, no counter"
expect '205#02' "RPDO1 EXHAUST"
expect '205#00' "RPDO1 HOLD"
expect '205#01' "RPDO1 FILL"
expect '305#803E' "RPDO2 u = 0 (raw 16000)"
expect '185#01' "TPDO1 on the lower stop"
expect '185#00' "TPDO1 off the stop (lifting)"
expect '285#00000000' "TPDO2 at rest (0 MPa gauge, x = 0)"
expect '285#[0-9A-F]{2}[2-6][0-9A-F]{3}[0-7][0-9A-F]' "TPDO2 during the lift (0.26..0.9 MPa gauge, x > 0)"
n=$(grep -c ' 000#0105$' $D)
[ "$n" = 1 ] && pass "one NMT start (the node never fell back)" || fail "$n NMT starts"
# the boot-up comes before the NMT start, which comes before any TPDO
awk '/ 705#00$/ && !b { b = NR } / 000#0105$/ && !s { s = NR } / (185|285)#/ && !t { t = NR }
     END { exit !(b && s && t && b < s && s < t) }' $D \
  && pass "order: boot-up, NMT start, then the first TPDO" || fail "boot-up / NMT start / TPDO order"

# every period: RPDO1, RPDO2, SYNC back to back from pamhild; one SYNC per
# period: as many SYNCs as pamhild ran periods (its summary)
periods=$(sed -n 's/.*: \([0-9]*\) periods, .*/\1/p' /tmp/hild.log)
syncs=$(grep -c ' 080#$' $D)
awk -v p="$periods" -v s="$syncs" 'BEGIN { d = p - s; if (d < 0) d = -d; exit !(p > 0 && d <= 2) }' \
  && pass "one SYNC per period: $syncs SYNCs, $periods periods" || fail "$syncs SYNCs for $periods periods"
# (the master's frames only: a node answering late may interleave its TPDOs)
awk '{ i = substr($3, 1, 3) } i == "000" || i == "205" || i == "305" || i == "080" { id[++n] = i }
     END { for (k = 3; k <= n; k++) if (id[k] == "080") { s++; if (id[k-1] == "305" && id[k-2] == "205") ok++ }
           printf "%d of %d SYNCs right after RPDO1 + RPDO2 (master frames)\n", ok, s; exit !(s > 0 && ok == s) }' $D \
  && pass "each period pamhild sends RPDO1, RPDO2, then SYNC" || fail "RPDO1, RPDO2, SYNC not together"
# SYNC spacing. A guest that cannot keep up overruns and skips periods
# (overrun_policy skip), so the intervals stretch with the guest's speed;
# what does not depend on it: never faster than the rate (median >= 0.8
# period), and the time from the first to the last SYNC is the periods
# pamhild ran plus the ones it says it skipped (its summary), within 5 %.
awk '/ 080#$/ { t = substr($1, 2, length($1) - 2); if (p) print (t - p) * 1e3; p = t }' $D > /tmp/sync_dt
med=$(pctl /tmp/sync_dt 0.5)
skipped=$(sed -n 's/.* periods, [0-9]* overruns (\([0-9]*\) periods skipped).*/\1/p' /tmp/hild.log)
span=$(awk '/ 080#$/ { t = substr($1, 2, length($1) - 2); if (!f) f = t; l = t } END { printf "%.3f", (l - f) * 1e3 }' $D)
echo "SYNC intervals: median $med ms (period $RIG_PERIOD_MS ms); first to last SYNC $span ms;" \
  "pamhild ran $periods periods and skipped ${skipped:-?}"
awk -v m="$med" -v t="$RIG_PERIOD_MS" 'BEGIN { exit !(m != "" && m >= 0.8 * t) }' \
  && pass "SYNC never faster than the rate: median interval $med ms (period $RIG_PERIOD_MS ms)" \
  || fail "SYNC median interval $med ms, period $RIG_PERIOD_MS ms"
awk -v s="$span" -v p="$periods" -v k="$skipped" -v t="$RIG_PERIOD_MS" \
  'BEGIN { w = (p - 1 + k) * t; d = s - w; if (d < 0) d = -d; exit !(k != "" && p > 1 && d <= 0.05 * w) }' \
  && pass "SYNCs span the periods run + skipped: $span ms vs ($periods - 1 + $skipped) x $RIG_PERIOD_MS ms" \
  || fail "SYNCs span $span ms, not ($periods - 1 + ${skipped:-?}) x $RIG_PERIOD_MS ms within 5 %"
# the node answers each SYNC with TPDO1 + TPDO2 (once operational)
tp=$(sed -n 's/.* tpdo_pairs=\([0-9]*\) .*/\1/p' /tmp/emu.log)
t1=$(grep -c ' 185#' $D) t2=$(grep -c ' 285#' $D)
[ -n "$tp" ] && [ "$t1" = "$tp" ] && [ "$t2" = "$tp" ] \
  && pass "TPDO1 and TPDO2 answer each SYNC: $t2 pairs on the bus, $tp sent by the node" \
  || fail "TPDO1 $t1 / TPDO2 $t2 on the bus, node sent $tp pairs"
awk '/ 080#$/ { s++ } / 285#/ { if (++t > s) early++ } END { exit early > 0 }' $D \
  && pass "every TPDO2 answers a SYNC sent before it" || fail "more TPDO2s than SYNCs at some point"
# heartbeat every heartbeat_period_ms (100 ms) while operational
awk '/ 705#05$/ { t = substr($1, 2, length($1) - 2); if (p) print (t - p) * 1e3; p = t }' $D > /tmp/hb_dt
hb=$(pctl /tmp/hb_dt 0.5)
awk -v m="$hb" 'BEGIN { exit !(m >= 90 && m <= 130) }' \
  && pass "heartbeat every $hb ms (median; heartbeat_period_ms 100)" || fail "heartbeat median interval $hb ms"
echo "--- pamhild"; cat /tmp/hild.log
echo "--- emulator"; cat /tmp/emu.log
exit $RC
