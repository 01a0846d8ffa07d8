# rig_identify.sh (guest) - identification through the CAN path (issue 14):
# pamrig-emu (the node) runs a plant whose m_M, h, zeta and r differ from the
# defaults (+20 %, +25 %, -20 %, +13 %); pamhild --mode rig --can vcan0 with
# the default twin records every period while pamctl excite plays two
# excitations (seeds 1 and 2). pamhild's recording, cut between the two, is
# identified by pamsim identify (the first half) and validated (the second).
# Judged: every identifiable parameter within 3 % of the node's; the held-out
# x residual p99 at least 5x smaller than the default twin's; then pamhild
# restarted with the identified [plant] section: ServerStatus's
# residual_x_p99_m over a third excitation at least 3x smaller than the
# default twin's over the first two. The residual and separation monitors are off:
# the default twin is wrong on purpose.
. /etc/pamhil/rig_common.sh
rig_rate_choose

T_M_M=12 T_H=1250 T_ZETA=24 T_R=0.017
write_rig_ini "separation_enabled = false"
start_emu /tmp/emu.log --set m_M=$T_M_M --set h=$T_H --set zeta=$T_ZETA --set r=$T_R
start_hild /tmp/hild.log --record /tmp/rec.csv
for s in 1 2; do
  pamctl --timeout 30s excite --duration 20 --seed $s --record /tmp/ex$s.csv > /tmp/ex$s.out 2>&1
  rc=$?
  cat /tmp/ex$s.out
  [ $rc = 0 ] && pass "pamctl excite --seed $s in rig mode" || fail "pamctl excite --seed $s: exit $rc"
done
pamctl --timeout 30s status --json > /tmp/status1.json
stop $HILD_PID
echo "ServerStatus, default twin: $(cat /tmp/status1.json)"
before_p99=$(jnum /tmp/status1.json residual_x_p99_m)
samples=$(jnum /tmp/status1.json residual_samples)
awk -v n="$samples" 'BEGIN { exit !(n > 0) }' && pass "ServerStatus: residual over $samples measured periods" \
  || fail "ServerStatus: no residual samples"

# pamhild's recording, cut where the second excitation began (its first row)
t2=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } { print $c["t_s"]; exit }' /tmp/ex2.csv)
awk -F, -v t2="$t2" 'NR == 1 { print > "/tmp/r1.csv"; print > "/tmp/r2.csv"; for (i = 1; i <= NF; i++) c[$i] = i; next }
  { print > ($c["t_s"] < t2 ? "/tmp/r1.csv" : "/tmp/r2.csv") }' /tmp/rec.csv
echo "pamhild's recording: $(wc -l < /tmp/r1.csv) + $(wc -l < /tmp/r2.csv) rows (cut at t = $t2 s)"
pamsim identify /tmp/r1.csv --validate /tmp/r2.csv --params m_M,h,zeta,r --json > /tmp/id.json 2> /tmp/id.err
rc=$?
cat /tmp/id.err /tmp/id.json
[ $rc = 0 ] && pass "pamsim identify on the rig recording" || fail "pamsim identify: exit $rc"
n_ident=0
for kv in m_M=$T_M_M h=$T_H zeta=$T_ZETA r=$T_R; do
  k=${kv%%=*} want=${kv#*=}
  set -- $(sed -n "s/.*\"$k\": {\"value\": \([^,]*\), \"stderr\": \([^,]*\), \"identifiable\": \([a-z]*\).*/\1 \2 \3/p" /tmp/id.json)
  if [ "$3" = true ]; then
    n_ident=$((n_ident + 1))
    within "$k identified (stderr $2)" "$1" "$want" 0.03
  else
    echo "note: $k not identifiable from the rig recording"
  fi
done
[ $n_ident -ge 2 ] && pass "$n_ident of 4 parameters identifiable" || fail "only $n_ident of 4 identifiable"
vb=$(sed -n 's/.*"validate": {.*"p99_x_m_before": \([^,]*\),.*/\1/p' /tmp/id.json)
va=$(sed -n 's/.*"validate": {.*"p99_x_m_after": \([^,]*\),.*/\1/p' /tmp/id.json)
awk -v b="$vb" -v a="$va" 'BEGIN { exit !(b != "" && a != "" && 5 * a <= b) }' \
  && pass "held-out x residual p99: $vb m with the defaults, $va m identified" \
  || fail "held-out x residual p99: $vb m with the defaults, $va m identified: not 5x smaller"

# pamhild with the identified [plant] section: the twin residual in ServerStatus
pamsim identify /tmp/r1.csv --params m_M,h,zeta,r > /tmp/id.txt 2>&1
cp $RIG_INI /tmp/rig-identified.ini
sed -n '/^\[plant\]/,$p' /tmp/id.txt >> /tmp/rig-identified.ini
RIG_INI=/tmp/rig-identified.ini
start_hild /tmp/hild2.log --record /tmp/rec3.csv
pamctl --timeout 30s excite --duration 20 --seed 3 --record /tmp/ex3.csv > /tmp/ex3.out 2>&1 \
  || fail "pamctl excite --seed 3 with the identified twin"
cat /tmp/ex3.out
pamctl --timeout 30s status --json > /tmp/status2.json
stop $HILD_PID
after_p99=$(jnum /tmp/status2.json residual_x_p99_m)
echo "ServerStatus residual_x_p99_m: default twin $before_p99 m, identified twin $after_p99 m"
# (the ServerStatus residual compares each sample with the twin of its own
# period: a node that answers late adds the motion of the lag to it)
awk -v b="$before_p99" -v a="$after_p99" 'BEGIN { exit !(b != "" && a != "" && 3 * a <= b) }' \
  && pass "the identified twin's residual p99 ($after_p99 m) at least 3x below the default's ($before_p99 m)" \
  || fail "the identified twin's residual p99 $after_p99 m, the default's $before_p99 m"

stop_emu
echo "--- pamhild"; cat /tmp/hild.log /tmp/hild2.log
exit $RC
