# server/pamhild: the daemon. Everything but main() is in pamhild_parts, which
# the unit tests and fuzz targets link on their own.
pamhild_parts_lib = static_library('pamhild_parts',
  'runtime.c', 'spsc_ring.c', 'timing_hist.c', 'validate.c', 'config.c', 'plant_state.c', 'recorder.c',
  'rt_plan.c', 'rt_loop.c', 'comms.c', 'publisher.c', 'server.c', 'stimulus_file.c',
  'rec_tap.c', 'blackbox.c', 'record_name.c',   # the MCAP recording's channels and the black box
  'backends.c',                                 # the modes' tables: the core's and the rig's
  c_args : ['-DPAMHIL_VERSION="' + meson.project_version() + '"'],
  dependencies : [hil_core_dep, hil_rig_dep, pamhil_common_dep, pamsecurity_dep, pammcap_dep, inih_dep, pamcan_dep, pamconfig_dep, thread_dep, m_dep])
pamhild_parts_dep = declare_dependency(link_with : pamhild_parts_lib,
  include_directories : include_directories('.'),
  dependencies : [hil_core_dep, hil_rig_dep, pamhil_common_dep, pamsecurity_dep, pammcap_dep, inih_dep, pamcan_dep, pamconfig_dep, thread_dep, m_dep])

pamhild = executable('pamhild',
  'pamhild.c', 'args.c', 'lifecycle.c',
  dependencies : [pamhild_parts_dep],
  export_dynamic : false,
  install : true)
