name: wd
duration: 5
server:
  mode: sim
  safety: {watchdog_timeout_s: 0.05, actions.watchdog: "safe,block", safe_valve: exhaust}
controller:
  command: "build/examples/pamhil-pid 0.5 --rig-id {rig_id} --domain {domain}"
  stop_at: 2
expect:
  - watchdog: {slack_ms: 2}
  - no_trip: {to: 1.9}
  - {name: late, no_rejected: }
