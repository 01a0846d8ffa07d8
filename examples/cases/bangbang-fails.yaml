# MEANT TO FAIL: a tracking bound the bang-bang controller cannot meet (its
# dead band leaves a steady error above 0.5 mm). This is what a failure
# looks like: `pamhil-test run` prints FAIL with the expectation, the measured
# value and the bound, and exits 1.
suite: bangbang
name: tight-tracking
duration: 4
server: {mode: lockstep, rate: 1000}
controller:
  command: "{examples}/pamhil-bangbang 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration {duration}"
reference:
  - {at: 0, hold: 0.8}
expect:
  - settle: {value: 0.8, tolerance: 0.01, by: 1.5}
  - {name: tight-tracking, rms_error: {max: 0.0005, from: 2, to: 4}}
