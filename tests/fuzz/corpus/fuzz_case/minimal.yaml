duration: 1
controller: {command: c}
