sp_add_library(sp_core
  SOURCES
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
    eval/relit_error.cpp
    eval/light_classes.cpp
    eval/self_validation.cpp
    eval/acquisition_report.cpp
    eval/format.cpp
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
add_subdirectory(io)
add_subdirectory(lab)
add_subdirectory(calib)
