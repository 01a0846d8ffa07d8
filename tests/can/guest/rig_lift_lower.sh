# rig_lift_lower.sh (guest) - the paper's lift-lower cycle in rig mode, all in
# the guest on vcan0: pamrig-emu (the node, fresh: at rest), pamhild --mode
# rig --can vcan0, and pamctl scenario lift-lower --json as the DDS
# controller (Cyclone pinned to the guest's lo). pamhild refuses the plant
# reset in rig mode, so pamctl starts the run from the rest the fresh node is
# in. The headline figures must be within 5 % of pamsim scenario lift-lower
# (the same plant offline); every PlantState must be flagged measured and the
# measured - twin residual must stay small; no safety trip during the run.
. /etc/pamhil/rig_common.sh
rig_rate_choose

# the reference: the same plant offline at the rig's rate (the 1 kHz
# figures differ from these by < 0.01 %)
pamsim scenario lift-lower --json --rate $RIG_RATE > /tmp/sim.json || fail "pamsim scenario lift-lower"
echo "pamsim ($RIG_RATE Hz):  $(cat /tmp/sim.json)"

write_rig_ini
start_emu /tmp/emu.log --trace /tmp/emu.csv
start_hild /tmp/hild.log --record /tmp/rec.csv
pamctl --timeout 30s scenario lift-lower --json --verbose > /tmp/rig.json 2> /tmp/scenario.err
src=$?
# PlantState as a DDS client sees it, after the run (a second subscriber
# during the run would only load the guest)
rec_s=$(awk -v r=$RIG_RATE 'BEGIN { s = 200 / r; print (s > 1 ? s : 1) }') # 200 periods, >= 1 s
pamctl --timeout 30s record /tmp/states.csv --for ${rec_s}s > /tmp/record.out 2>&1
echo "pamhild rig ($RIG_RATE Hz): $(cat /tmp/rig.json)"
cat /tmp/scenario.err /tmp/record.out
[ $src = 0 ] && pass "pamctl scenario lift-lower in rig mode (exit 0)" || fail "pamctl scenario lift-lower exit $src"
grep -q 'safety layer was tripped' /tmp/scenario.err && fail "the safety layer tripped during the run"
grep -q 'PLANT_RESET: a real rig cannot be reset' /tmp/hild.log \
  && fail "pamctl asked a rig for a plant reset" || pass "pamctl did not ask the rig for a plant reset"

for k in max_arm_position_m max_arm_velocity_m_s lift_time_s lower_time_s; do
  within "$k rig vs sim" "$(jnum /tmp/rig.json $k)" "$(jnum /tmp/sim.json $k)" 0.05
done

# PlantState over DDS: every state flagged measured
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { n++; if ($c["measured"] != 1) u++ } END { print n + 0, u + 0 }' /tmp/states.csv > /tmp/states.sum
read n unmeasured < /tmp/states.sum
# (>= 50 of the 200 periods: a slow guest skips periods, UDP may drop some)
[ "$n" -ge 50 ] && [ "$unmeasured" = 0 ] && pass "all $n PlantStates (pamctl record, $rec_s s) flagged measured" \
  || fail "PlantStates: $unmeasured of $n not flagged measured (want >= 50, all measured)"

stop $HILD_PID # the recording is complete when pamhild has exited
# the residual measured - twin over the scenario (FILL and EXHAUST periods)
# from pamhild's own recording, which is what PlantState carries. It
# compares the sample drained at the period start with the twin after the
# period's step, so it holds one period of motion (0.5 mm per ms at the
# peak speed) plus whatever the node's answers lag under TCG.
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { v = $c["valve_mode"]; if (v != 0 && v != 2) next
    m++; if ($c["safety_state"] != 0) tripped++; if ($c["measured"] != 1) u++
    r = $c["residual_x_m"]; print (r < 0 ? -r : r) > "/tmp/res_x"
    p = $c["residual_pressure_MPa"]; print (p < 0 ? -p : p) > "/tmp/res_p" }
  END { print m + 0, tripped + 0, u + 0 }' /tmp/rec.csv > /tmp/rec.sum
read m tripped unmeasured < /tmp/rec.sum
m_min=$((15 * RIG_RATE / 2)) # FILL 4 s + EXHAUST 4 s, 0.5 s of slack
if [ "$m" -lt $m_min ]; then fail "only $m scenario periods in pamhild's recording (want >= $m_min)"
else
  [ "$tripped" = 0 ] && [ "$unmeasured" = 0 ] && pass "$m scenario periods measured, none tripped" \
    || fail "scenario periods: $tripped tripped, $unmeasured not measured (of $m)"
  rx50=$(pctl /tmp/res_x 0.5) rx99=$(pctl /tmp/res_x 0.99) rxmax=$(pctl /tmp/res_x 1)
  rp99=$(pctl /tmp/res_p 0.99)
  echo "residual |x meas - x twin| over $m periods: p50 $rx50 p99 $rx99 max $rxmax m; |p| p99 $rp99 MPa"
  # single late answers may exceed residual_max_m (rig_common.sh: 5 mm, or
  # 3 periods of peak motion at the lower rates); the safety layer trips
  # only after residual_debounce (20 ms of periods) in a row over it
  lim99=$(awk -v t=$RIG_PERIOD_MS 'BEGIN { print 1e-3 * t }') # 2 periods of peak motion
  limmax=$(awk -v t=$RIG_PERIOD_MS 'BEGIN { r = 2e-3 * t; print (r > 10e-3 ? r : 10e-3) }') # 4, >= 10 mm
  awk -v a="$rx99" -v b="$rxmax" -v l="$lim99" -v x="$limmax" 'BEGIN { exit !(a <= l && b <= x) }' \
    && pass "x residual small (p99 <= $lim99 m, max <= $limmax m)" \
    || fail "x residual too large (p99 $rx99, max $rxmax m)"
  # the sensor saturates at 0 gauge where the model dips below atmosphere
  awk -v a="$rp99" 'BEGIN { exit !(a <= 0.02) }' && pass "pressure residual p99 <= 0.02 MPa" \
    || fail "pressure residual p99 $rp99 MPa > 0.02"
fi

stop_emu
echo "--- pamhild"; cat /tmp/hild.log
echo "--- emulator"; cat /tmp/emu.log
grep -q ' EXIT ' /tmp/emu.log || fail "emulator did not exit cleanly"
exit $RC
