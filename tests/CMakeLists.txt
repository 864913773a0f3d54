add_subdirectory(core)
add_subdirectory(hw)
add_subdirectory(app)
add_subdirectory(bench)
