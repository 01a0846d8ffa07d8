# The bang-bang controller (examples/pamhil-bangbang.c) on the step to 0.8 m.
suite: bangbang
name: step-0.8
duration: 6
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-bangbang 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
reference:
  - {at: 0, hold: 0.8}
expect:
  - settle: {value: 0.8, tolerance: 0.01, by: 1.5}
  - overshoot: {max: 0.02}
  - no_trip: {}
  - no_rejected: {}
