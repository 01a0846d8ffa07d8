# tests/soak (to be filled in)
