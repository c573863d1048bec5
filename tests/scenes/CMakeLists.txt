# Tests of scenes/ (owner: fill in).
