# server/core: the period (hil_core), also used offline by pamsim; no DDS, no
# threads, no hardware.
# One backend per mode behind an ops table (hil_backend.h): the model's (sim,
# lockstep) here; a machine's in its own library (server/rig/).
hil_core_lib = static_library('hil_core', 'hil_core.c', 'backend.c', 'backend_model.c',
  'hil_noise.c', 'hil_stimulus.c',
  dependencies : [pamplant_dep, pamsafety_dep, m_dep])
hil_core_dep = declare_dependency(link_with : hil_core_lib,
  include_directories : include_directories('.'),
  dependencies : [pamplant_dep, pamsafety_dep])
