# idl/: the wire contract every program links. idlc turns pamhil.idl into the
# C types and their serialization descriptors; pamhil_topics.c adds what the
# IDL cannot say (topic names, QoS, reject-cause names).
pamhil_idl_gen = custom_target('pamhil_idl',
  input : 'pamhil.idl',
  output : ['pamhil.c', 'pamhil.h'],
  command : [idlc, '-Wno-implicit-extensibility', '-o', '@OUTDIR@', '@INPUT@'])

pamhil_idl_lib = static_library('pamhil_idl', pamhil_idl_gen,
  dependencies : cyclonedds_dep,
  c_args : ['-Wno-unused-parameter', '-Wno-missing-field-initializers'])

pamhil_idl_dep = declare_dependency(
  link_with : pamhil_idl_lib,
  sources : pamhil_idl_gen[1],   # the header, so dependents wait for it
  include_directories : include_directories('.'),
  dependencies : cyclonedds_dep)

pamhil_common_lib = static_library('pamhil_common',
  'pamhil_topics.c',      # topic names, QoS, reject-cause names
  'pamhil_recording.c',   # the CSV schema of a recording and its writer
  dependencies : pamhil_idl_dep)
pamhil_common_dep = declare_dependency(link_with : pamhil_common_lib,
  include_directories : include_directories('.'),
  dependencies : pamhil_idl_dep)

# the recorded types as JSON and their JSON Schemas (MCAP recordings): the
# types' header only, no DDS library
pamhil_json_lib = static_library('pamhil_json', 'pamhil_json.c', pamhil_idl_gen[1],
  dependencies : [cyclonedds_dep.partial_dependency(compile_args : true, includes : true), m_dep])
pamhil_json_dep = declare_dependency(link_with : pamhil_json_lib,
  sources : pamhil_idl_gen[1],
  include_directories : include_directories('.'),
  dependencies : [cyclonedds_dep.partial_dependency(compile_args : true, includes : true), m_dep])

# DDS Security from `--security DIR/NAME`: the files checked with OpenSSL, the
# participant's dds.sec.* properties (docs/security.md)
libcrypto_dep = dependency('libcrypto')
pamhil_security_lib = static_library('pamhil_security', 'pamhil_security.c',
  dependencies : [cyclonedds_dep, libcrypto_dep])
pamhil_security_dep = declare_dependency(link_with : pamhil_security_lib,
  include_directories : include_directories('.'),
  dependencies : [cyclonedds_dep, libcrypto_dep])

# the same contract compiled position-independent, for libpamhil-client (a
# shared library that carries it inside: server/client/)
pamhil_contract_pic_lib = static_library('pamhil_contract_pic', pamhil_idl_gen,
  'pamhil_topics.c', 'pamhil_security.c',
  pic : true,
  dependencies : [cyclonedds_dep, libcrypto_dep],
  c_args : ['-Wno-unused-parameter', '-Wno-missing-field-initializers'])
pamhil_contract_pic_dep = declare_dependency(link_with : pamhil_contract_pic_lib,
  sources : pamhil_idl_gen[1],
  include_directories : include_directories('.'),
  dependencies : [cyclonedds_dep, libcrypto_dep])
