# Tests of the file formats. Names: core/<test>.
sp_add_test(core npy SOURCES test_npy.cpp DEPS sp_core_io)
sp_add_test(core tensor_file SOURCES test_tensor_file.cpp DEPS sp_core_io)
sp_add_test(core image_file SOURCES test_image_file.cpp DEPS sp_core_io)
