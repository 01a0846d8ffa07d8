# Seeded random draws of the manipulator's mass m_M and damping h (each draw
# one case, the same draws on every machine), with a 100 Hz controller
# (10 periods per StepRequest).
suite: pid-random
name: step
seed: 2026
duration: 4
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-pid 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
  rate: 100
reference:
  - {at: 0, hold: 0.8}
sweep:
  random: {draws: 4, params: {m_M: [7, 13], h: [700, 1300]}}
expect:
  - settle: {value: 0.8, tolerance: 0.02, by: 3.0}
  - no_trip: {}
