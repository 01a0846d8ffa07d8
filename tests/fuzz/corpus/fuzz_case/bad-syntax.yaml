duration: [1, 2
controller: {command: c}
