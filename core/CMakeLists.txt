sp_add_library(sp_core
  SOURCES
    base/format.cpp
    tensor/ray_space.cpp
    tensor/image.cpp
    tensor/hierarchical_tensor.cpp
    tensor/tone_map.cpp
    engine/measurement.cpp
    engine/method.cpp
    engine/dense_measurement.cpp
    engine/scheduler.cpp
    engine/rank1_test.cpp
    engine/acquisition.cpp
    engine/forwarding_measurement.cpp
    engine/relit_error.cpp
    engine/light_classes.cpp
    eval/self_validation.cpp
    eval/acquisition_report.cpp
    baselines/lanczos.cpp
    baselines/brute_force.cpp
    eval/method_runner.cpp
    eval/bench.cpp
    run/capture_tap.cpp
    run/run_controller.cpp
  DEPS Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json)
# The flat render's kernels (loops over a block's rays, a few channels each) run a third faster
# at -O3 than at -O2 (relight_bench on a complete light field).
set_source_files_properties(tensor/hierarchical_tensor.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CONFIG:Release,RelWithDebInfo>:-O3>")
# The sensor models (camera response and noise, Bayer mosaic, HDR merge), below the virtual lab,
# the calibration and the hardware layer alike.
sp_add_library(sp_core_sensor
  SOURCES sensor/camera_model.cpp sensor/hdr.cpp sensor/repeat_noise.cpp
  DEPS sp_core)
add_subdirectory(io)
add_subdirectory(lab)
add_subdirectory(calib)
