# A +1 mm bias on the position sensor at 3 s: the controller holds the
# reading at 0.8 m, so the true contraction settles one bias below (X_M = K x,
# K = 5: 5 mm of arm position).
suite: pid
name: position-sensor-bias
duration: 6
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-pid 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
reference:
  - {at: 0, hold: 0.8}
faults:
  - {at: 3.0, kind: sensor-bias, channel: position, value: 0.001}
expect:
  - {name: reading-held, settle: {value: 0.8, tolerance: 0.01, by: 4.5}}
  - {name: true-position-off, value: {signal: true_x_m, at: 5.9, min: 0.1565, max: 0.1595}}
  - no_trip: {}
