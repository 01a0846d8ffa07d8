# server/pamrig-emu: the rig emulator, a CiA 401 node on SocketCAN driving
# the plant model (docs/can.md).
pamemu_faults_lib = static_library('pamemu_faults', 'emu_faults.c', dependencies : m_dep)
pamemu_faults_dep = declare_dependency(link_with : pamemu_faults_lib,
  include_directories : include_directories('.'))

pamrig_emu = executable('pamrig-emu',
  'pamrig_emu.c',   # main: set up, run, tear down
  'emu_cli.c',      # the command line and the INI file
  'emu_run.c',      # the poll loop, signals, the EXIT line
  'emu_sync.c',     # frames in, the SYNC: outputs applied, plant step, TPDOs
  'emu_bus.c',      # frames out, the error counter, the bus timers
  'emu_inject.c',   # what each fault does, the fault schedule
  'emu_stdin.c',    # fault lines on stdin
  'emu_trace.c',    # the --trace CSV
  'emu_log.c',      # the clock and the event log
  dependencies : [pamcan_dep, pamemu_faults_dep, pamplant_dep, inih_dep, m_dep],
  install : true)
