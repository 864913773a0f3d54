# Tests of the core library (numerics and the acquisition engine). Names: core/<test>.
# tensor: a full render runs on threads of its own (tsan as below).
sp_add_test(core tensor SOURCES test_tensor.cpp DEPS sp_core LABELS tsan)
sp_add_test(core scheduler SOURCES test_scheduler.cpp DEPS sp_core)
# The suite's own skip policy: skipped outside CI, failed under CI=true.
sp_add_test(core skip_policy SOURCES test_skip_policy.cpp)
# engine: about 35 s here, but several minutes under AddressSanitizer (three 64x64 acquisitions
# through the virtual lab in tensorIsTheSameOnAnyNumberOfThreads alone), hence the timeout.
sp_add_test(core engine SOURCES test_engine.cpp DEPS sp_core sp_lab LABELS stability TIMEOUT 900)
# engine_threads: the engine's tests and renders on 1, 2 and 4 threads, alone, so that it also
# runs under the tsan preset (the whole engine suite would take too long there).
add_test(NAME core/engine_threads COMMAND test_core_engine tensorIsTheSameOnAnyNumberOfThreads)
set_tests_properties(core/engine_threads PROPERTIES LABELS "core;tsan" TIMEOUT 600
  SKIP_REGULAR_EXPRESSION "SKIP   : "
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen;SP_SOURCE_DIR=${PROJECT_SOURCE_DIR};SP_BINARY_DIR=${PROJECT_BINARY_DIR}")
add_dependencies(tests_tsan test_core_engine)
# tsan: these run threads of their own, and run again under the tsan preset.
sp_add_test(core controller SOURCES test_controller.cpp DEPS sp_core sp_lab LABELS tsan)
sp_add_test(core faults SOURCES test_faults.cpp DEPS sp_core sp_core_io sp_lab LABELS tsan)
sp_add_test(core baselines SOURCES test_baselines.cpp DEPS sp_core sp_lab)
sp_add_test(core light_classes SOURCES test_light_classes.cpp DEPS sp_core)
# The message of a refused option, from the option structs across core.
sp_add_test(core check SOURCES test_check.cpp DEPS sp_core sp_lab sp_calib sp_core_source)
# The layers point down, from the #include lines of core, hw, ui and app.
sp_add_test(core layers SOURCES test_layers.cpp)
add_subdirectory(io)
add_subdirectory(lab)
add_subdirectory(calib)
sp_add_test(core foreign_family SOURCES test_foreign_family.cpp DEPS sp_core sp_foreign_scenes LABELS stability)
