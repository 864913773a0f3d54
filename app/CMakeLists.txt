configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/app/version.h @ONLY)

sp_add_executable(symphoto-cli
  SOURCES
    cli/main.cpp
    cli/scene_source.cpp
    cli/acquire_command.cpp
    cli/relight_command.cpp
    cli/scene_commands.cpp
    cli/bench_command.cpp
    cli/loopback_command.cpp
    cli/calibrate_command.cpp
    cli/rig_options.cpp
    cli/option_checks.cpp
    cli/progress_line.cpp
  DEPS sp_core sp_core_io sp_core_source sp_lab sp_hw sp_ui sp_calib sp_lab_mirror CLI11::CLI11)
target_include_directories(symphoto-cli PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/include)
add_subdirectory(gui)

include(GNUInstallDirs)
install(TARGETS symphoto-cli symphoto RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
