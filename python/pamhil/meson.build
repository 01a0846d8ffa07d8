pamhil_py_sources = ['__init__.py', '_client.py', '_constants.py', '_errors.py', '_lib.py', '_types.py']
install_data(pamhil_py_sources, install_dir : pamhil_py_purelib / 'pamhil')
pamhil_py_build = []
foreach f : pamhil_py_sources
  pamhil_py_build += configure_file(input : f, output : f, copy : true)
endforeach
# the installed library's directory, for a library the dynamic linker does not know yet
pamhil_py_build += configure_file(input : '_install.py.in', output : '_install.py',
  configuration : {'LIBDIR' : get_option('prefix') / get_option('libdir')},
  install : true, install_dir : pamhil_py_purelib / 'pamhil')
