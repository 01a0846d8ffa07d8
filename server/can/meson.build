# server/can: rig mode's CAN side. libpamcan (CiA 401 codec, SocketCAN I/O,
# the per-period rig master, the [can] config) for pamhild and the tests, and
# pamrig-emu, the rig emulator (a CiA 401 node driving the plant model).
pamcan_lib = static_library('pamcan',
  'canopen401.c', 'can_config.c', 'socketcan.c', 'rig_master.c', 'rig_node.c',
  dependencies : m_dep)
pamcan_dep = declare_dependency(link_with : pamcan_lib,
  include_directories : include_directories('.'),
  dependencies : m_dep)

# the emulator's fault commands (a library of their own for the unit tests)
pamemu_faults_lib = static_library('pamemu_faults', 'emu_faults.c', dependencies : m_dep)
pamemu_faults_dep = declare_dependency(link_with : pamemu_faults_lib,
  include_directories : include_directories('.'))

pamrig_emu = executable('pamrig-emu', 'pamrig_emu.c',
  dependencies : [pamcan_dep, pamemu_faults_dep, pamplant_dep, inih_dep, m_dep],
  install : true)
