# server/core: the period (hil_core), also used offline by pamsim; no DDS, no
# threads.
hil_core_lib = static_library('hil_core', 'hil_core.c',
  dependencies : [pamplant_dep, pamsafety_dep])
hil_core_dep = declare_dependency(link_with : hil_core_lib,
  include_directories : include_directories('.'),
  dependencies : [pamplant_dep, pamsafety_dep])
