# libpamsafety: the monitors and the latched safety state machine (pure
# functions, allocation-free; every file is on the RT path).
pamsafety_lib = static_library('pamsafety',
  'load_estimate.c',
  'monitors.c',
  'safety_config.c',
  'safety_fsm.c',
  'safety_names.c',
  include_directories : include_directories('.'),
  dependencies : [m_dep],
)
pamsafety_dep = declare_dependency(
  link_with : pamsafety_lib,
  include_directories : include_directories('.'),
  dependencies : [m_dep],
)
