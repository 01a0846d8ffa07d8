# server/pamrig-emu: the rig emulator, a CiA 401 node on SocketCAN driving
# the plant model (docs/can.md).
pamemu_faults_lib = static_library('pamemu_faults', 'emu_faults.c', dependencies : m_dep)
pamemu_faults_dep = declare_dependency(link_with : pamemu_faults_lib,
  include_directories : include_directories('.'))

pamrig_emu = executable('pamrig-emu', 'pamrig_emu.c',
  dependencies : [pamcan_dep, pamemu_faults_dep, pamplant_dep, inih_dep, m_dep],
  install : true)
