duration: 1
controller: {command: c}
reference:
  - {at: 1, hold: 0.5}
  - {at: 0.5, hold: 0.6, ramp: {to: 1}}
faults:
  - {at: 2, kind: sensor-bias}
