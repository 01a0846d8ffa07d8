# pamhil-soak's package, beside the configured pamhil-soak in the build tree
# and under datadir/pamhil/python when installed (pamhil-soak looks in both)
foreach m : ['__init__.py', 'cli.py', 'common.py', 'cyclictest.py', 'events.py', 'faults.py',
             'hist.py', 'ledger.py', 'main.py', 'netns.py', 'places.py', 'plots.py',
             'processes.py', 'recording.py', 'report.py', 'soak.py', 'summary.py']
  configure_file(input : m, output : m, copy : true)
  install_data(m, install_dir : get_option('datadir') / 'pamhil' / 'python' / 'soaklib')
endforeach
