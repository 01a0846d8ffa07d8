# The test bench's throughput (docs/benchmarks.md, "pamhil-test"): 100 seeded
# random draws of the PID's step response, 2 s of plant time each, lockstep at
# 1 kHz. Run: meson compile -C build bench-cases
suite: bench
name: sweep
seed: 100
duration: 2
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-pid 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
reference:
  - {at: 0, hold: 0.8}
sweep:
  random: {draws: 100, params: {m: [25, 35], h: [900, 1200]}}
expect:
  - settle: {value: 0.8, tolerance: 0.02, by: 1.5}
  - no_trip: {}
