# server/: the DDS Security checks, the CAN library, the period core, the rig
# backend, the configuration schema and the programs, one folder each
# (docs/architecture.md).
subdir('security')
subdir('can')
subdir('core')
subdir('rig')
subdir('config')
subdir('mcap')
subdir('client')
subdir('pamhild')
subdir('pamsim')
subdir('pamctl')
subdir('pamrig-emu')
subdir('pamhil-test')
subdir('pamhil-bridge')
subdir('pamhil-keys')
