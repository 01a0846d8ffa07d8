# server/can (to be filled in)
