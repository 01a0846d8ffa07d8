# server/config: libpamconfig, the schema of pamhild's configuration (every
# key of every section: type, bound, default, unit, meaning), its value checks
# and the cross-field rules it owns. pamhild, pamhil-test and the docs' key
# table read it. hil_core.h gives it enum hil_mode only: it links no hil_core.
pamconfig_lib = static_library('pamconfig',
  'config_own.c', 'config_schema.c', 'config_rules.c',
  dependencies : [pamplant_dep, pamsafety_dep, pamcan_dep, pamhil_common_dep,
                  hil_core_dep.partial_dependency(includes : true, compile_args : true), m_dep])
pamconfig_dep = declare_dependency(link_with : pamconfig_lib,
  include_directories : include_directories('.'),
  dependencies : [pamplant_dep, pamsafety_dep, pamcan_dep, pamhil_common_dep,
                  hil_core_dep.partial_dependency(includes : true, compile_args : true), m_dep])
