sp_add_test(core virtual_lab SOURCES test_virtual_lab.cpp DEPS sp_lab)
