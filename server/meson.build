# server/: the period core, the CAN library and the programs, one folder each
# (docs/architecture.md).
subdir('can')
subdir('core')
subdir('mcap')
subdir('client')
subdir('pamhild')
subdir('pamsim')
subdir('pamctl')
subdir('pamrig-emu')
subdir('pamhil-test')
subdir('pamhil-bridge')
subdir('pamhil-keys')
