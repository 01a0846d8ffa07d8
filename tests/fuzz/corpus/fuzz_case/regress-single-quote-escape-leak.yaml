name: full-case
suite: s- te.A
seed: 42
duration: 10
timeout: 30.5
server:
  mode: sim
  rate: 500
  plant: {m: 25, inertia: lever, p_S: "0.5", muscle: DMSP-20, n: 1.4}
  safety: {watchdog_timeout_s: 0.2, actions.watchdog: "damper,hold", enabled: false,
           safe_valve: "prop:-0.5"}
  config: {state_decimation: 2, operator_force_max_N: 300, damper_always_on: ''''''''''''''''''''''''''''''''''''''''''''''''''''''''''''''''''''''''true}
  initial: {x: 0.1, pressure_MPa_gauge: 0.3}
controller:
  command: "ctl --rig {rig_id} --domain {domain} --rate {rate} --t {duration} --seed {seed} --out {out} ${HOME}"
  rate: 250
  stop_at: 9
reference:
  - {at: 0, hold: 0.5}
  - {at: 1, ramp: {to: 0.7, duration: 0.5}}
  - {at: 2, sine: {offset: 0.6, a 0.02, by: 1.5}}
  - settle: {tolerance: 0.1, by: 9}
  - no_trip:
