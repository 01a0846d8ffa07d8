# idl/: the wire contract every program links. idlc turns pamhil.idl into the
# C types and their serialization descriptors; pamhil_topics.c adds what the
# IDL cannot say (topic names, QoS); gen_types.py the one description of
# the types and their names (pamhil_types.h).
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

# the contract, pure (the types' header only, no DDS library): the one
# description of every IDL type and enumeration (pamhil_types.h, generated
# from pamhil.idl), the text rules, the recording's schema, writer and reader
pamhil_types_gen = custom_target('pamhil_types_tables',
  input : 'pamhil.idl',
  output : 'pamhil_types.c',
  command : [python3_sys, gen_types_py, 'types', '@INPUT@', '@OUTPUT@'],
  depend_files : gen_types_py)
pamhil_header_only_dep = cyclonedds_dep.partial_dependency(compile_args : true, includes : true)
pamhil_contract_lib = static_library('pamhil_contract', pamhil_types_gen,
  'pamhil_names.c',       # lookups in the tables, the names programs print
  'pamhil_text.c',        # the one UTF-8 check and JSON string writer
  'pamhil_recording.c',   # the CSV schema of a recording and its writer
  'pamhil_recording_read.c', # ... and its reader
  pamhil_idl_gen[1],
  dependencies : pamhil_header_only_dep)
pamhil_contract_dep = declare_dependency(link_with : pamhil_contract_lib,
  sources : pamhil_idl_gen[1],
  include_directories : include_directories('.'),
  dependencies : pamhil_header_only_dep)

pamhil_common_lib = static_library('pamhil_common',
  'pamhil_topics.c',      # topic names, QoS, reader/writer helpers
  dependencies : [pamhil_idl_dep, pamhil_contract_dep])
pamhil_common_dep = declare_dependency(link_with : pamhil_common_lib,
  include_directories : include_directories('.'),
  dependencies : [pamhil_idl_dep, pamhil_contract_dep])

# the recorded types as JSON and their JSON Schemas (MCAP recordings): the
# types' header only, no DDS library
pamhil_json_lib = static_library('pamhil_json', 'pamhil_json.c', pamhil_idl_gen[1],
  dependencies : [pamhil_contract_dep, m_dep])
pamhil_json_dep = declare_dependency(link_with : pamhil_json_lib,
  sources : pamhil_idl_gen[1],
  include_directories : include_directories('.'),
  dependencies : [pamhil_contract_dep, m_dep])

# the same contract compiled position-independent, for libpamhil-client (a
# shared library that carries it inside: server/client/)
pamhil_contract_pic_lib = static_library('pamhil_contract_pic', pamhil_idl_gen,
  'pamhil_topics.c', pamhil_types_gen, 'pamhil_names.c', 'pamhil_text.c',
  'pamhil_recording.c', 'pamhil_recording_read.c',
  pic : true,
  dependencies : cyclonedds_dep,
  c_args : ['-Wno-unused-parameter', '-Wno-missing-field-initializers'])
pamhil_contract_pic_dep = declare_dependency(link_with : pamhil_contract_pic_lib,
  sources : pamhil_idl_gen[1],
  include_directories : include_directories('.'),
  dependencies : cyclonedds_dep)
