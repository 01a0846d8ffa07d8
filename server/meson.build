# server/: pamhild (the RT server) and its command-line tools.
subdir('common')

# the period logic, also used offline by pamsim (no DDS in it)
hil_core_lib = static_library('hil_core', 'hil_core.c',
  dependencies : [pamplant_dep, pamsafety_dep])
hil_core_dep = declare_dependency(link_with : hil_core_lib,
  include_directories : include_directories('.'),
  dependencies : [pamplant_dep, pamsafety_dep])

subdir('can')

# pieces of pamhild that unit tests and fuzz targets link on their own
pamhild_parts_lib = static_library('pamhild_parts',
  'spsc_ring.c', 'timing_hist.c', 'validate.c', 'config.c', 'recorder.c',
  dependencies : [hil_core_dep, pamhil_common_dep, inih_dep, pamcan_dep])
pamhild_parts_dep = declare_dependency(link_with : pamhild_parts_lib,
  include_directories : include_directories('.'),
  dependencies : [hil_core_dep, pamhil_common_dep, inih_dep, pamcan_dep])

pamhild = executable('pamhild',
  'pamhild.c', 'rt_loop.c', 'comms.c', 'publisher.c',
  dependencies : [pamhild_parts_dep, pamhil_common_dep, thread_dep, m_dep],
  export_dynamic : false,
  install : true)

subdir('pamsim')
subdir('pamctl')
