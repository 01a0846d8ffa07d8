# The PID's step response over a grid of load mass m and viscous damping h.
suite: pid-sweep
name: step
duration: 4
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-pid 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
reference:
  - {at: 0, hold: 0.8}
sweep:
  grid: {m: [25, 30, 35], h: [900, 1200]}
expect:
  - settle: {value: 0.8, tolerance: 0.015, by: 2.5}
  - no_trip: {}
