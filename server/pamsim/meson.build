# server/pamsim (to be filled in)
