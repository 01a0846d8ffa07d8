pamhil_py_sources = ['__init__.py', '_client.py', '_constants.py', '_errors.py', '_lib.py', '_types.py']
install_data(pamhil_py_sources, install_dir : pamhil_py_purelib / 'pamhil')
pamhil_py_build = []
foreach f : pamhil_py_sources
  pamhil_py_build += configure_file(input : f, output : f, copy : true)
endforeach
