# server/client/: libpamhil-client, the one client session of pamhild
# (docs/client.md). A shared library with the contract (idl/) inside, the
# public header pamhil/client.h (plain C, no DDS) and pamhil-client.pc, all
# installed by `meson install`.
pamhil_client_map = files('libpamhil-client.map')
pamhil_client_lib = shared_library('pamhil-client',
  'client_convert.c',   # the wire types as the public structs, asserted alike
  'client_session.c',   # participant, readers, listener, the hand-off, the inbox
  'client_send.c',      # the commands and their confirmation by echo
  'client_lockstep.c',  # first contact, the step, the loop on the receive thread
  version : '0.1.0',
  soversion : '0',
  include_directories : include_directories('.'),
  dependencies : [pamhil_contract_pic_dep, thread_dep, m_dep],
  link_args : ['-Wl,--version-script=' + (meson.current_source_dir() / 'libpamhil-client.map')],
  link_depends : pamhil_client_map,
  install : true)
install_headers('pamhil/client.h', subdir : 'pamhil')

pkgconfig = import('pkgconfig')
pkgconfig.generate(pamhil_client_lib,
  name : 'pamhil-client',
  filebase : 'pamhil-client',
  description : 'libpamhil-client: a client session of the pamhil HIL server (pamhild)',
  version : '0.1.0')

# for the programs of this build: the header only, no DDS
pamhil_client_dep = declare_dependency(link_with : pamhil_client_lib,
  include_directories : include_directories('.'),
  dependencies : thread_dep)
