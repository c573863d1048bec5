# Tests of skinning/ (owner: fill in).
