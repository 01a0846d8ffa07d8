# tests/soak: pamhil-soak (the orchestrator, python3) and the controller it
# runs (pamhil-soak-controller), both installed; the soak, network-fault and
# restart tests (suites 'soak' and 'integration'). docs/realtime.md.
soak_program_lib = static_library('soak_program', 'soak_program.c',
  dependencies : [example_laws_dep, m_dep])
soak_program_dep = declare_dependency(link_with : soak_program_lib,
  include_directories : include_directories('.'),
  dependencies : [example_laws_dep, m_dep])

pamhil_soak_controller = executable('pamhil-soak-controller', 'soak_controller.c',
  dependencies : [soak_program_dep, pamhil_common_dep, pamsecurity_dep],
  install : true)

# a recording's safety states replayed through libpamsafety offline
pamhil_safety_replay = executable('pamhil-safety-replay', 'safety_replay.c',
  dependencies : [hil_core_dep, m_dep],
  install : true)
# the recorded false trip of a stressed soak, replayed (docs/realtime.md)
test('safety_replay', find_program('python3'),
  args : [files('test_safety_replay.py'), pamhil_safety_replay,
          files('data' / 'false-separation-excerpt.csv')],
  suite : ['soak', 'unit'], timeout : 60)

# the orchestrator, runnable from the build tree too (it finds its programs
# beside itself, in the build tree, or on PATH)
soak_conf = configuration_data()
soak_conf.set('LOOPBACK_XML_SOURCE', cyclone_loopback_xml)
soak_conf.set('PAMHIL_DATADIR', get_option('prefix') / get_option('datadir') / 'pamhil')
soak_conf.set('BUILD_ROOT', meson.project_build_root())
pamhil_soak = configure_file(input : 'pamhil-soak.py', output : 'pamhil-soak',
  configuration : soak_conf,
  install : true, install_dir : get_option('bindir'), install_mode : 'rwxr-xr-x')
subdir('soaklib')
# its default DDS configuration: loopback only (never Cyclone's default here)
install_data(cyclone_loopback_xml, install_dir : get_option('datadir') / 'pamhil')

test_soak_program = executable('test_soak_program', 'test_soak_program.c',
  dependencies : [soak_program_dep, cmocka_dep])
test('soak_program', test_soak_program, suite : ['soak'])

# the program closed around hil_core (no DDS, no clock), with controller stalls
test_soak_loop = executable('test_soak_loop', 'test_soak_loop.c',
  dependencies : [soak_program_dep, hil_core_dep, cmocka_dep])
test('soak_loop', test_soak_loop, suite : ['soak', 'unit'], timeout : 60)

soak_python = find_program('python3')
soak_env = environment()
soak_env.set('CYCLONEDDS_URI', cyclone_uri)
soak_env.set('PAMHIL_BUILD_ROOT', meson.project_build_root())
soak_env.set('PAMHIL_SOURCE_ROOT', meson.project_source_root())
soak_env.set('PYTHONDONTWRITEBYTECODE', '1')
soak_depends = [pamhild, pamhil_soak_controller, pamctl_exe]

# [name, script, DDS domain (40..59: ours), timeout]. Not parallel: they pin
# to both cores and measure timing.
foreach t : [
    ['soak_short', 'test_soak_short.py', 40, 240],
    ['netns_loss', 'test_netns_loss.py', 41, 240],
    ['restart_controller', 'test_restart_controller.py', 42, 180],
    ['restart_server', 'test_restart_server.py', 43, 180],
  ]
  test(t[0], soak_python,
    args : [files('..' / 'integration' / t[1]), '--domain', t[2].to_string(),
            '--soak', meson.current_build_dir() / 'pamhil-soak'],
    env : soak_env, depends : soak_depends,
    suite : ['soak', 'integration'], timeout : t[3], is_parallel : false)
endforeach
