# tests/: unit (plant, safety, server pieces), integration (over DDS on
# loopback), can (qemu + vcan), soak, fuzz; bench/ holds benchmarks (not tests).
test_env = environment()
test_env.set('CYCLONEDDS_URI', cyclone_uri)
test_env.set('PAMHIL_BUILD_ROOT', meson.project_build_root())
test_env.set('PAMHIL_SOURCE_ROOT', meson.project_source_root())

subdir('unit/plant')
subdir('unit/safety')
subdir('unit/server')
subdir('unit/pamhild')
subdir('unit/idl')
subdir('unit/config')
subdir('unit/mcap')
subdir('unit/pamhil-test')
subdir('unit/bridge')
subdir('unit/security')
subdir('unit/client')
subdir('integration')
subdir('client')
subdir('can')
subdir('soak')
subdir('fuzz')
subdir('bench')
subdir('python')

# the offline pamsim carries nothing of the rig's CAN side (server/rig/ and
# libpamcan are pamhild's only)
test('pamsim_no_can', find_program('sh'),
  args : ['-c', 'n=$(nm "$1" | grep -c -e pam_can_ -e pam_rig_master -e hil_backend_rig); ' +
          'echo "$n CAN / rig symbols in $1"; [ "$n" -eq 0 ]', 'sh', pamsim_exe],
  suite : ['unit'])

# the layers of docs/architecture.md: no include or link cycle between files
# or modules, every include and every linked symbol allowed by its layer
test('layers', find_program('python3'),
  args : [meson.project_source_root() / 'scripts' / 'check-layers.py',
          '--build', meson.project_build_root()],
  depends : [pamhild, pamctl_exe, pamsim_exe, pamrig_emu, pamhil_bridge_exe],
  suite : ['unit'], timeout : 120)
