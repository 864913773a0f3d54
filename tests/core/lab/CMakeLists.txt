# Simulated scenes of the virtual lab.
sp_add_test(core scenes SOURCES test_scenes.cpp DEPS sp_lab)
include(virtual_lab_tests.cmake OPTIONAL)
