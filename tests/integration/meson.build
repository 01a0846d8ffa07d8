# integration tests: pamhild and clients over DDS on loopback
subdir('ctl')
