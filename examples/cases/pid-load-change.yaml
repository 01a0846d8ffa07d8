# A 5 kg load change at 3 s (30 -> 35 kg) while the PID holds 0.8 m.
suite: pid
name: load-change-5kg
duration: 6
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-pid 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
reference:
  - {at: 0, hold: 0.8}
faults:
  - {at: 3.0, kind: load, value: 35}
expect:
  - {name: load-applied, value: {signal: load_kg, at: 3.1, min: 34.99, max: 35.01}}
  - {name: sag, peak: {signal: tracking_error_m, abs: true, from: 3, to: 4, max: 0.05}}
  - {name: recovers, settle: {value: 0.8, tolerance: 0.01, by: 4.5}}
  - no_trip: {}
