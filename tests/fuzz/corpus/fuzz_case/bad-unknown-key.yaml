duration: 1
controller: {command: c}
sever: {rate: 100}
