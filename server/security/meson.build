# server/security: DDS Security from `--security DIR/NAME`: the files checked
# with OpenSSL, the participant's dds.sec.* properties (docs/security.md).
# Every DDS program links it; nothing of the wire contract.
libcrypto_dep = dependency('libcrypto')
pamsecurity_lib = static_library('pamsecurity', 'pamhil_security.c',
  pic : true,   # libpamhil-client (a shared library) carries it too
  dependencies : [cyclonedds_dep, libcrypto_dep])
pamsecurity_dep = declare_dependency(link_with : pamsecurity_lib,
  include_directories : include_directories('.'),
  dependencies : [cyclonedds_dep, libcrypto_dep])
