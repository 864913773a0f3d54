# Tests of the core library (numerics and the acquisition engine). Names: core/<test>.
