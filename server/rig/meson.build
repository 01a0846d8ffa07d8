# server/rig: the rig backend (hil_backend.h's table for mode rig) on
# libpamcan's rig master. Only pamhild links it: the offline tools carry no CAN.
hil_rig_lib = static_library('hil_rig', 'backend_rig.c',
  dependencies : [hil_core_dep, pamcan_dep])
hil_rig_dep = declare_dependency(link_with : hil_rig_lib,
  include_directories : include_directories('.'),
  dependencies : [hil_core_dep, pamcan_dep])
