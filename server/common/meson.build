# server/common: code shared by pamhild, pamctl and the example controllers.
pamhil_common_lib = static_library('pamhil_common', 'pamhil_topics.c',
  dependencies : pamhil_idl_dep)
pamhil_common_dep = declare_dependency(link_with : pamhil_common_lib,
  include_directories : include_directories('.'),
  dependencies : pamhil_idl_dep)
