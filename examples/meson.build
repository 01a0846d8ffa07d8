# examples (to be filled in)
