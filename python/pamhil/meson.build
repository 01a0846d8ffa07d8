pamhil_py_sources = ['__init__.py', '_client.py', '_constants.py', '_errors.py', '_lib.py', '_types.py']
python3_debian.install_sources(files(pamhil_py_sources), subdir : 'pamhil', pure : true)
pamhil_py_build = []
foreach f : pamhil_py_sources
  pamhil_py_build += configure_file(input : f, output : f, copy : true)
endforeach
pamhil_py_dir = meson.current_build_dir() / '..'
