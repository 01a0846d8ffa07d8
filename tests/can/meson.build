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
