# server/pamctl (to be filled in)
