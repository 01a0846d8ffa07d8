# tests/can: the rig's CAN side. Suite "canframe": host unit tests of the
# CiA 401 codec, the [can] config and the socket-free master and node (no CAN
# needed). Suite "can": guest tests on the real Linux CAN stack, each booting
# Debian's kernel in qemu with vcan (qemu-run.sh); skipped (77) without qemu.
can_test_support = static_library('pamcan_test_support', 'cantext.c',
  dependencies : pamcan_dep)
can_alloc_count = files('alloc_count.c')

test('canframe',
  executable('test_canframe', 'test_canframe.c', can_alloc_count,
    link_with : can_test_support,
    dependencies : [pamcan_dep, cmocka_dep, m_dep]),
  suite : 'canframe', env : test_env)

# the emulator's fault commands
test('emu_faults',
  executable('test_emu_faults', 'test_emu_faults.c',
    dependencies : [pamemu_faults_dep, cmocka_dep, m_dep]),
  suite : 'canframe', env : test_env)

# pamhild's rig path (hil_core + safety on the socket-free master and a node
# with a plant), with the node's answers punctual, late and in bursts
test('rig_core',
  executable('test_rig_core', 'test_rig_core.c',
    dependencies : [pamcan_dep, hil_rig_dep, cmocka_dep, m_dep]),
  suite : 'canframe', env : test_env)

# the CAN-path latency probe of bench_can_latency.sh (runs in the guest)
pamcan_latency = executable('pamcan-latency', 'pamcan_latency.c',
  dependencies : [pamcan_dep, pamhil_common_dep, thread_dep, m_dep])

# ---- suite "can": inside qemu on the real SocketCAN stack ----
pamcan_testmaster = executable('pamcan-testmaster', 'pamcan_testmaster.c', can_alloc_count,
  dependencies : [pamcan_dep, pamplant_dep, m_dep])

if not get_option('can_qemu_tests').disabled()
  qemu_run = find_program('qemu-run.sh')
  # every guest script waits on conditions with guest_common.sh
  guest_common = ['-f', meson.current_source_dir() / 'guest' / 'guest_common.sh' + ':/etc/pamhil/guest_common.sh']
  can_guest_tests = {
    'can_lift_lower' : 'guest/lift_lower.sh',
    'can_heartbeat' : 'guest/heartbeat.sh',
    'can_bus_errors' : 'guest/bus_errors.sh',
    'can_candump' : 'guest/candump.sh',
  }
  foreach name, script : can_guest_tests
    # one qemu boot per test; serial, since TCG wants both cores
    test(name, qemu_run,
      args : ['-t', '240', '-g', files(script), '-b', pamrig_emu, '-b', pamcan_testmaster] + guest_common,
      depends : [pamrig_emu, pamcan_testmaster],
      suite : 'can', env : test_env, timeout : 300, is_parallel : false)
  endforeach

  # pamhild --mode rig in the guest with pamrig-emu and pamctl as the DDS
  # controller (Cyclone pinned to the guest's lo); dynamic binaries bring
  # their libraries (qemu-run.sh copies what ldd names). Each measures the
  # guest's speed first and picks the rig rate (rig_common.sh); a slow host
  # makes them longer (60-120 s at 40 % of the cores): wider timeouts.
  rig_guest_files = guest_common + [
    '-f', meson.project_source_root() / 'tests' / 'cyclonedds-loopback.xml' + ':/etc/pamhil/cyclonedds-loopback.xml',
    '-f', meson.current_source_dir() / 'guest' / 'rig_common.sh' + ':/etc/pamhil/rig_common.sh',
    '-e', 'CYCLONEDDS_URI=file:///etc/pamhil/cyclonedds-loopback.xml',
  ]
  rig_guest_tests = {
    'can_rig_lift_lower' : 'guest/rig_lift_lower.sh',
    'can_rig_faults' : 'guest/rig_faults.sh',
    'can_rig_candump' : 'guest/rig_candump.sh',
    'can_rig_identify' : 'guest/rig_identify.sh',
  }
  foreach name, script : rig_guest_tests
    test(name, qemu_run,
      args : ['-t', '420', '-g', files(script), '-b', pamrig_emu, '-b', pamhild,
              '-b', pamctl_exe, '-b', pamsim_exe] + rig_guest_files,
      depends : [pamrig_emu, pamhild, pamctl_exe, pamsim_exe],
      suite : 'can', env : test_env, timeout : 480, is_parallel : false)
  endforeach
endif
