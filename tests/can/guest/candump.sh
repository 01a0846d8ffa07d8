# candump.sh (guest) - candump -L of a short rig run on vcan0 (classic) and
# vcan1 (CAN FD) must contain the frames docs/can.md describes, byte for
# byte where they are fixed (node 5, default mapping and scaling).
# candump listens before anything is sent (a marker frame it has written
# proves it), and everything sent is in its file before it is stopped (a
# second marker after the last frame: a socket receives in order), whatever
# the guest's speed and whoever the scheduler runs first.
. /etc/pamhil/guest_common.sh
command -v candump >/dev/null || { echo "SKIP: no candump (can-utils) in the guest"; exit 77; }
NODE="--can node_id=5"
rc=0
# 8 MiB of socket buffer (-r), drops reported (-d): candump runs at normal
# priority beside the SCHED_FIFO master and node (5 frames per 1 ms period);
# a guest the host starves for tens of ms overflowed the default buffer
DUMP_OPTS="-L -d -r 8388608"
candump $DUMP_OPTS -D vcan0,0:0,#FFFFFFFF > /tmp/dump0.raw 2> /tmp/dump0.err &
dump=$!
wait_dump_mark vcan0 /tmp/dump0.raw 01 || { echo "FAIL: candump on vcan0 wrote nothing"; rc=1; }
pamrig-emu -i vcan0 $NODE --no-stdin --log /tmp/emu.log \
  --fault 0.3:emcy:0x8130 --fault 0.35:emcy:0 --fault 0.6:bus-off:0.05 \
  --fault 0.9:garbage --fault 1.0:preop &
emu=$!
pamcan-testmaster -i vcan0 $NODE --cycle 0:0.5:1.5 --expect-count nmt_starts:2 || rc=1
kill $emu; wait $emu
wait_dump_mark vcan0 /tmp/dump0.raw 02 || { echo "FAIL: candump on vcan0 fell behind"; rc=1; }
kill $dump; wait $dump
drop_marks /tmp/dump0.raw | grep -v DROPCOUNT > /tmp/dump0.log
echo "--- CAN FD on vcan1"
candump $DUMP_OPTS vcan1 > /tmp/dump1.raw 2> /tmp/dump1.err &
dump=$!
wait_dump_mark vcan1 /tmp/dump1.raw 01 || { echo "FAIL: candump on vcan1 wrote nothing"; rc=1; }
# the emulator reads the same INI file pamhild would (sections other than [can]
# and [plant] are pamhild's); plant time follows the measured SYNC period and
# TPDOs carry the state at the SYNC, as a real node samples
cat > /tmp/rig.ini <<INI
[server]
mode = rig
[dds]
insecure = true
[can]
iface = vcan1
node_id = 5
fd = true
sync_counter = 16
[plant]
m = 20
INI
pamrig-emu --config /tmp/rig.ini --period-ms measured --sample at-sync --no-stdin \
  --log /tmp/emu1.log &
emu=$!
pamcan-testmaster -i vcan1 $NODE --can fd=true --can sync_counter=16 --hold 0.3 || rc=1
kill $emu; wait $emu
wait_dump_mark vcan1 /tmp/dump1.raw 02 || { echo "FAIL: candump on vcan1 fell behind"; rc=1; }
kill $dump; wait $dump
drop_marks /tmp/dump1.raw | grep -v DROPCOUNT > /tmp/dump1.log
for i in 0 1; do
  if cat /tmp/dump$i.raw /tmp/dump$i.err | grep -q DROPCOUNT; then
    echo "FAIL: candump on vcan$i dropped frames: $(grep -h DROPCOUNT /tmp/dump$i.raw /tmp/dump$i.err | tail -1)"; rc=1
  else echo "PASS: candump on vcan$i dropped no frame"; fi
done

expect() { # file, pattern (grep -E), what
  n=$(grep -cE "$2" "$1")
  if [ "$n" -gt 0 ]; then echo "PASS: $3: $n x $(grep -m1 -E "$2" "$1" | cut -d' ' -f2-)"
  else echo "FAIL: $3: no line matching '$2'"; rc=1; fi
}
D=/tmp/dump0.log
expect $D ' vcan0 705#00$'           "boot-up (heartbeat 0x700+n, state 0x00)"
expect $D ' vcan0 000#0105$'         "NMT start node 5"
expect $D ' vcan0 705#7F$'           "heartbeat pre-operational"
expect $D ' vcan0 705#05$'           "heartbeat operational"
expect $D ' vcan0 080#$'             "SYNC without counter"
expect $D ' vcan0 205#00$'           "RPDO1 HOLD"
expect $D ' vcan0 205#01$'           "RPDO1 FILL"
expect $D ' vcan0 205#02$'           "RPDO1 EXHAUST"
expect $D ' vcan0 305#803E$'         "RPDO2 u = 0 (raw 16000)"
expect $D ' vcan0 185#01$'           "TPDO1 lower stop"
expect $D ' vcan0 285#00000000$'     "TPDO2 at rest (0 MPa gauge, x = 0)"
expect $D ' vcan0 285#[0-9A-F]{2}[2-6][0-9A-F]{3}[0-7][0-9A-F]$' "TPDO2 during the lift (0.26..0.9 MPa gauge, x > 0)"
expect $D ' vcan0 085#3081010000000000$' "EMCY 0x8130 register 0x01"
expect $D ' vcan0 085#0000000000000000$' "EMCY error reset"
expect $D ' vcan0 20000240#'         "error frame BUSOFF (+CNT)"
expect $D ' vcan0 20000300#'         "error frame RESTARTED (+CNT)"
expect $D ' vcan0 123#00$'           "garbage: unknown id"
expect $D ' vcan0 285#000000$'       "garbage: short TPDO2"
expect $D ' vcan0 285#FF7F0000$'     "garbage: TPDO2 pressure out of range"
expect $D ' vcan0 705#03$'           "garbage: heartbeat with no NMT state"
expect $D ' vcan0 185#R'             "garbage: TPDO1 remote request"
expect /tmp/dump1.log ' vcan1 285##[15][0-9A-F]{8}$' "CAN FD TPDO2"
expect /tmp/dump1.log ' vcan1 205##[15][0-9A-F]{2}$' "CAN FD RPDO1"
expect /tmp/dump1.log ' vcan1 080##[15]01$'  "CAN FD SYNC, counter 1"
expect /tmp/dump1.log ' vcan1 080##[15]10$'  "CAN FD SYNC, counter 16 (then 1 again)"
grep -q 'START iface=vcan1 node=5 fd=1 period=measured sample=at-sync' /tmp/emu1.log \
  && echo "PASS: pamrig-emu took iface, node and fd from --config" \
  || { echo "FAIL: pamrig-emu --config"; cat /tmp/emu1.log; rc=1; }
echo "--- $(wc -l < $D) frames on vcan0; the first 24, then 15 from the lift:"
head -24 $D
sed -n '1500,1514p' $D
echo "--- CAN FD, first 12 of $(wc -l < /tmp/dump1.log)"
head -12 /tmp/dump1.log
exit $rc
