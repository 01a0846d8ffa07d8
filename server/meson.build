# server/: pamhild (the RT server) and its command-line tools.
subdir('common')
subdir('pamsim')
subdir('can')
subdir('pamctl')
