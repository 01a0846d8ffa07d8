# bench_latency.sh (guest) - the CAN path's latency at 1 kHz, SYNC -> TPDO
# -> PlantState, beside baselines measured in the same guest run (run by
# tests/can/bench_can_latency.sh; a benchmark, not a test). One clock: the
# guest's CLOCK_MONOTONIC (kernel timestamps moved onto it).
#   baselines: cyclictest at 1 kHz (the guest's own wake latency), a CAN echo
#   round trip (pamcan-latency ping / echo: the floor of a node's answer),
#   ddsperf ping-pong at 1 kHz (the DDS one-way floor);
#   the run: pamrig-emu (node 5, SCHED_FIFO 90, cpu 0) + pamhild --mode rig
#   (1 kHz, SCHED_FIFO 80, cpu 1) + pamctl (FILL / EXHAUST, so that every
#   sample differs) + pamcan-latency listen (candump-like capture with kernel
#   timestamps and a PlantState subscriber, SCHED_FIFO 70, cpu 1 beside
#   pamhild's RT thread: cpu 0 keeps the node, pamhild's DDS threads, pamctl).
# BENCH_DECIMATION=N: pamhild publishes every Nth PlantState (default 1).
RIG_RATE=1000
. /etc/pamhil/rig_common.sh
S=${BENCH_S:-3}     # seconds per valve phase (4 phases)
B=${BASE_S:-5}      # seconds per baseline

# stats FILE - "p50 p99 max" of a cyclictest histogram (-h) in us
# (zero-padded numbers: busybox awk would read 000123 as octal)
ct_stats() {
  awk 'function num(s) { sub(/^0+/, "", s); return s + 0 }
       /^[0-9]+ [0-9]+$/ { c[num($1)] = num($2); n += num($2) } /# Max Latencies/ { mx = num($4) }
       END { for (i = 0; i <= 20000; i++) { s += c[i]; if (!a && s >= 0.5 * n) a = i; if (!b && s >= 0.99 * n) b = i }
             print a, b, mx }' "$1"
}
# RESULT NAME n N p50 X p99 Y max Z -> "X Y Z"
res() { awk -v k="$2" '$1 == "RESULT" && $2 == k { print $6, $8, $10 }' "$1"; }

echo "== baseline: cyclictest -m -p 80 -i 1000 -a 1 -D $B"
if command -v cyclictest >/dev/null; then
  cyclictest -m -p 80 -i 1000 -a 1 -t 1 -D $B -q -h 20000 > /tmp/ct.out 2>&1
  CT=$(ct_stats /tmp/ct.out)
else CT="nan nan nan"; echo "note: no cyclictest in the guest"; fi

echo "== baseline: CAN echo round trip, 1 kHz, ${B}000 frames (echo SCHED_FIFO 90 cpu 0, ping 80 cpu 1)"
rx0=$(can_receivers vcan0)
taskset -c 0 pamcan-latency echo -i vcan0 --rt 90 &
echo_pid=$!
wait_until 30 more_receivers vcan0 $rx0 || echo "note: the echo registered no CAN receiver"
taskset -c 1 pamcan-latency ping -i vcan0 --count ${B}000 --rate 1000 --rt 80 > /tmp/ping.out
stop $echo_pid
cat /tmp/ping.out
ECHO=$(res /tmp/ping.out can_echo_rtt_us)

echo "== baseline: ddsperf ping 1000Hz / pong for $B s (it prints half the round trip)"
if command -v ddsperf >/dev/null; then
  ddsperf -D $((B + 3)) pong > /dev/null 2>&1 &
  pong=$!
  sleep 0.5 # a head start only: the figures are the median of per-second windows
  ddsperf -D $B ping 1000Hz > /tmp/dds.out 2>&1
  wait $pong
  # per-second windows: the median of their p50 and of their p99
  grep -o '50% [0-9.]*us 90% [0-9.]*us 99% [0-9.]*us' /tmp/dds.out | sed 's/us//g' |
    awk '{ print $2 > "/tmp/dds50"; print $6 > "/tmp/dds99" }'
  DDS="$(pctl /tmp/dds50 0.5) $(pctl /tmp/dds99 0.5) $(sort -g /tmp/dds99 | tail -1)"
else DDS="nan nan nan"; echo "note: no ddsperf (cyclonedds-tools) in the guest"; fi

echo "== the CAN path: pamrig-emu + pamhild --mode rig at 1 kHz + pamctl, $((4 * S)) s"
# four pamctl runs one after the other: no watchdog between them; the safety
# layer runs every period, but a slow guest's late answers (stale PDOs, lost
# heartbeats, residual; a node later than pdo_stale_syncs SYNCs also shifts
# the sample times of its late answers once, which the separation monitor
# reads as a load drop) must not stop the motion the benchmark needs
write_rig_ini "watchdog_enabled = false" "can_enabled = false" "residual_enabled = false" \
  "separation_enabled = false"
# the probe first: it must see the NMT start (TPDO2 k answers the k-th SYNC
# after it), and the kernel turns receive timestamps on for everyone a moment
# after the first socket asks (frames before that are stamped when read)
rx0=$(can_receivers vcan0)
taskset -c 1 pamcan-latency listen -i vcan0 --node 5 --rt 70 --period-us 1000 --csv /tmp/lat.csv \
  > /tmp/lat.out 2>&1 &
lat=$!
wait_until 30 more_receivers vcan0 $rx0 || echo "note: the probe registered no CAN receiver"
# (the timestamps: the kernel enables them in deferred work, a moment after
# the socket asked; nothing shows when, so this one is a pause)
sleep 0.5
start_emu /tmp/emu.log
start_hild /tmp/hild.log --set server.state_decimation=${BENCH_DECIMATION:-1}
for v in fill exhaust fill exhaust; do
  pamctl --timeout 30s valve $v --for ${S}s > /dev/null || echo "note: pamctl valve $v failed"
done
stop $lat
stop $HILD_PID
stop_emu
cat /tmp/lat.out
grep 'periods,\|tripped' /tmp/hild.log
[ -d /mnt/host ] && grep -q /mnt/host /proc/mounts && cp /tmp/lat.csv /tmp/lat.out /tmp/hild.log /tmp/emu.log /mnt/host/
grep ' EXIT ' /tmp/emu.log
NODE=$(res /tmp/lat.out sync_to_tpdo2_us)
MASTER=$(res /tmp/lat.out tpdo2_to_state_us)
CLIENT=$(res /tmp/lat.out state_to_client_us)
TOTAL=$(res /tmp/lat.out sync_to_client_us)

echo "=== RESULTS (guest CLOCK_MONOTONIC, microseconds; ratio = leg / its baseline)"
awk -v ct="$CT" -v echo_="$ECHO" -v dds="$DDS" -v node="$NODE" -v master="$MASTER" \
    -v client="$CLIENT" -v total="$TOTAL" 'BEGIN {
  split(ct, C); split(echo_, E); split(dds, D); split(node, N); split(master, M)
  split(client, L); split(total, T)
  for (i = 1; i <= 3; i++) { P[i] = 1000 + C[i]; F[i] = P[i] + E[i] + D[i] }
  printf "%-34s %9s %9s %9s\n", "", "p50", "p99", "max"
  printf "%-34s %9.1f %9.1f %9.1f\n", "baseline cyclictest 1 kHz", C[1], C[2], C[3]
  printf "%-34s %9.1f %9.1f %9.1f\n", "baseline CAN echo round trip", E[1], E[2], E[3]
  printf "%-34s %9.1f %9.1f %9.1f\n", "baseline ddsperf one way", D[1], D[2], D[3]
  row("SYNC -> TPDO2 (node)", N, E, "CAN echo")
  row("TPDO2 -> PlantState (pamhild)", M, P, "1 period + cyclictest")
  row("PlantState -> client (DDS)", L, D, "ddsperf one way")
  row("SYNC -> client (total)", T, F, "sum of the three")
}
function ratio(a, b) { return b > 0 ? sprintf("%9.2f", a / b) : sprintf("%9s", "-") }
function row(name, v, b, bn) {
  printf "%-34s %9.1f %9.1f %9.1f\n", name, v[1], v[2], v[3]
  printf "%-34s %s %s %s   (/ %s)\n", "  ratio", ratio(v[1], b[1]), ratio(v[2], b[2]), ratio(v[3], b[3]), bn
}'
awk -v c="$CLIENT" 'BEGIN { split(c, v); exit !(v[1] > 100000) }' &&
  echo "WARNING: PlantStates reached the client $(echo $CLIENT | cut -d' ' -f1) us after their period (p50):" \
       "pamhild's publisher did not keep up with $RIG_RATE Hz in this guest and worked off a backlog" \
       "(its ring holds 32768 states); try BENCH_DECIMATION=4 or a quieter host"
echo "=== END"
exit 0
