# tests/can (to be filled in)
