# Real time: the bang-bang controller is killed at 2 s; the watchdog trips.
suite: bangbang
name: controller-killed
duration: 3
server:
  mode: sim
  rate: 1000
controller:
  command: "{examples}/pamhil-bangbang 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration 60"
  stop_at: 2.0
reference:
  - {at: 0, hold: 0.8}
expect:
  - watchdog: {slack_ms: 20}
