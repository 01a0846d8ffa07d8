# server/core: the period (hil_core), also used offline by pamsim; no DDS, no
# threads.
# One backend per mode behind an ops table (hil_backend.h); the rig's drives
# libpamcan's rig master.
hil_core_lib = static_library('hil_core', 'hil_core.c', 'backend.c', 'backend_model.c', 'backend_rig.c',
  'hil_noise.c', 'hil_stimulus.c',
  dependencies : [pamplant_dep, pamsafety_dep, pamcan_dep, m_dep])
hil_core_dep = declare_dependency(link_with : hil_core_lib,
  include_directories : include_directories('.'),
  dependencies : [pamplant_dep, pamsafety_dep, pamcan_dep])
