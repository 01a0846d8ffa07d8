# server/can: libpamcan, rig mode's CAN side (CiA 401 codec, SocketCAN I/O,
# the per-period rig master, the rig node's state machine, the [can] config).
# No programs: pamrig-emu is in server/pamrig-emu.
pamcan_lib = static_library('pamcan',
  'canopen401.c', 'can_config.c', 'socketcan.c', 'rig_master.c', 'rig_node.c',
  dependencies : m_dep)
pamcan_dep = declare_dependency(link_with : pamcan_lib,
  include_directories : include_directories('.'),
  dependencies : m_dep)
