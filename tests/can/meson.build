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

# ---- suite "can": inside qemu on the real SocketCAN stack ----
pamcan_testmaster = executable('pamcan-testmaster', 'pamcan_testmaster.c', can_alloc_count,
  dependencies : [pamcan_dep, pamplant_dep, m_dep])

if not get_option('can_qemu_tests').disabled()
  qemu_run = find_program('qemu-run.sh')
  can_guest_tests = {
    'can_lift_lower' : 'guest/lift_lower.sh',
    'can_heartbeat' : 'guest/heartbeat.sh',
    'can_bus_errors' : 'guest/bus_errors.sh',
    'can_candump' : 'guest/candump.sh',
  }
  foreach name, script : can_guest_tests
    # one qemu boot per test; serial, since TCG wants both cores
    test(name, qemu_run,
      args : ['-t', '240', '-g', files(script), '-b', pamrig_emu, '-b', pamcan_testmaster],
      depends : [pamrig_emu, pamcan_testmaster],
      suite : 'can', env : test_env, timeout : 300, is_parallel : false)
  endforeach
endif
