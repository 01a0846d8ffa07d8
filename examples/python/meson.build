# examples/python: controllers on the pamhil package (docs/python.md), copied
# into the build tree beside the C examples ({examples}/python/ of pamhil-test)
pid_py = configure_file(input : 'pid.py', output : 'pid.py', copy : true)
