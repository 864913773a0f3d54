# Simulated scenes of the virtual lab.
sp_add_test(core scenes SOURCES test_scenes.cpp DEPS sp_lab)
include(virtual_lab_tests.cmake OPTIONAL)
sp_add_test(core stability SOURCES test_stability.cpp DEPS sp_lab LABELS stability TIMEOUT 300)
