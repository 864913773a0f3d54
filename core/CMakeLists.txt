sp_add_library(sp_core
  SOURCES
    tensor/ray_space.cpp
    tensor/image.cpp
    tensor/hierarchical_tensor.cpp
    engine/measurement.cpp
    engine/dense_measurement.cpp
    engine/scheduler.cpp
    engine/rank1_test.cpp
    engine/acquisition.cpp
    engine/acquisition_controller.cpp
    eval/relit_error.cpp
    lab/dense_scenes.cpp
    eval/acquisition_report.cpp
    baselines/lanczos.cpp
    baselines/brute_force.cpp
  DEPS Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json)
add_subdirectory(io)
