# libpamsafety: the monitors and the latched safety state machine (pure
# functions, allocation-free; every file is on the RT path).
# the cause and state names, generated from idl/pamhil.idl (safety/ uses no
# other module, and keeps no copy of the names)
gen_types_py = files('../idl/gen_types.py')
pamsafety_names_gen = custom_target('pamsafety_names',
  input : '../idl/pamhil.idl',
  output : 'safety_names_gen.c',
  command : [python3_sys, gen_types_py, 'safety', '@INPUT@', '@OUTPUT@'],
  depend_files : gen_types_py)
pamsafety_lib = static_library('pamsafety', pamsafety_names_gen,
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
