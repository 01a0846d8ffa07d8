npm = find_program('npm', required : false)
if npm.found()
  console_files = custom_target('web_console',
    input : ['index.html', 'console.js', 'console.css', 'package-lock.json'],
    output : ['index.html', 'console.js', 'console.css', 'uPlot.iife.min.js', 'uPlot.min.css'],
    command : [find_program('bash'), files('bundle.sh'), meson.current_source_dir(), meson.current_build_dir()],
    build_by_default : true,
    install : true,
    install_dir : get_option('datadir') / 'pamhil' / 'console')
else
  message('npm not found: the web console is not bundled (pamhil-bridge serves no console)')
  console_files = []
endif
