# Tests of the core library (numerics and the acquisition engine). Names: core/<test>.
sp_add_test(core tensor SOURCES test_tensor.cpp DEPS sp_core)
sp_add_test(core scheduler SOURCES test_scheduler.cpp DEPS sp_core)
sp_add_test(core engine SOURCES test_engine.cpp DEPS sp_core sp_lab LABELS stability)
sp_add_test(core controller SOURCES test_controller.cpp DEPS sp_core sp_lab)
sp_add_test(core baselines SOURCES test_baselines.cpp DEPS sp_core sp_lab)
add_subdirectory(io)
add_subdirectory(lab)
