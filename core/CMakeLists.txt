# One library per folder, each linking only the folders below it (tests/core/test_layers.cpp
# checks the same order from the #include lines): base, tensor, sensor, engine, io, baselines,
# eval, run; lab and calib in their own folders.
sp_add_library(sp_core_base SOURCES base/format.cpp base/check.cpp)
sp_add_library(sp_core_tensor
  SOURCES
    tensor/ray_space.cpp
    tensor/image.cpp
    tensor/hierarchical_tensor.cpp
    tensor/tone_map.cpp
  DEPS sp_core_base Eigen3::Eigen Threads::Threads)
# The flat render's kernels (loops over a block's rays, a few channels each) run a third faster
# at -O3 than at -O2 (relight_bench on a complete light field).
set_source_files_properties(tensor/hierarchical_tensor.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CONFIG:Release,RelWithDebInfo>:-O3>")
# The sensor models (camera response and noise, Bayer mosaic, HDR merge), below the virtual lab,
# the calibration and the hardware layer alike.
sp_add_library(sp_core_sensor
  SOURCES sensor/camera_model.cpp sensor/hdr.cpp sensor/repeat_noise.cpp
  DEPS sp_core_tensor)
sp_add_library(sp_core_engine
  SOURCES
    engine/measurement.cpp
    engine/method.cpp
    engine/dense_measurement.cpp
    engine/scheduler.cpp
    engine/rank1_test.cpp
    engine/acquisition.cpp
    engine/forwarding_measurement.cpp
    engine/relit_error.cpp
    engine/light_classes.cpp
  DEPS sp_core_tensor sp_core_sensor)
sp_add_library(sp_core_baselines
  SOURCES baselines/lanczos.cpp baselines/brute_force.cpp
  DEPS sp_core_engine)
sp_add_library(sp_core_eval
  SOURCES
    eval/self_validation.cpp
    eval/acquisition_report.cpp
    eval/method_runner.cpp
    eval/bench.cpp
  DEPS sp_core_baselines nlohmann_json::nlohmann_json)
sp_add_library(sp_core_run
  SOURCES run/capture_tap.cpp run/run_controller.cpp
  DEPS sp_core_eval sp_core_io)
# sp_core: the numerics and the engine whole, for the layers above.
add_library(sp_core INTERFACE)
target_link_libraries(sp_core INTERFACE sp_core_run)
add_subdirectory(io)
add_subdirectory(lab)
add_subdirectory(calib)
add_subdirectory(source)
