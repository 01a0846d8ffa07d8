# examples/: controllers written on libpamhil-client (server/client) and the
# types and bounds of idl/, as a user outside this repository would write them.
example_laws_lib = static_library('example_laws', 'control_laws.c',
  dependencies : pamhil_idl_dep)
example_laws_dep = declare_dependency(link_with : example_laws_lib,
  include_directories : include_directories('.'),
  dependencies : pamhil_idl_dep)

# the examples' loop on libpamhil-client (server/client), the types of idl/
example_client_lib = static_library('example_client', 'pamhil_client.c', 'pamhil_reference.c', 'pamhil_steptime.c', 'pamhil_track.c',
  dependencies : [pamhil_client_dep, pamhil_common_dep, m_dep])
example_client_dep = declare_dependency(link_with : example_client_lib,
  include_directories : include_directories('.'),
  dependencies : [pamhil_client_dep, pamhil_common_dep, m_dep])

pamhil_bangbang_exe = executable('pamhil-bangbang', 'pamhil-bangbang.c',
  dependencies : [example_client_dep, example_laws_dep])
pamhil_pid_exe = executable('pamhil-pid', 'pamhil-pid.c',
  dependencies : [example_client_dep, example_laws_dep])
