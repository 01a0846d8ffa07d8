# Real time (sim mode): the controller is killed at 2 s of plant time; the
# command watchdog trips within its timeout of the last command applied.
suite: pid
name: controller-killed
duration: 3
server:
  mode: sim
  rate: 1000
  safety: {watchdog_timeout_s: 0.1}
controller:
  command: "{examples}/pamhil-pid 0.8 --rig-id {rig_id} --domain {domain} --rate {rate} --duration 60"
  stop_at: 2.0
reference:
  - {at: 0, hold: 0.8}
expect:
  - watchdog: {slack_ms: 20}
