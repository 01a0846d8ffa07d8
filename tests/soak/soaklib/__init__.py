"""soaklib - pamhil-soak's parts (the program is ../pamhil-soak.py):

  main, cli        the entry, the command line
  soak             one soak: start, main loop, finish
  processes        pamhild, the controller, stress-ng
  netns, faults    the network namespaces and loss; the faults on a schedule
  cyclictest       the latency baseline
  recording        the server's recording (FIFO) period by period
  ledger           every command sent, classified against the recording
  events           the controller's event log; trips against expected windows
  hist, summary    histograms; the JSON summary
  report, plots    the text report; gnuplot PNGs
  places, common   where programs are; shared names, clock and log
"""
