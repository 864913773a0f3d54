sp_add_library(sp_foreign_scenes SOURCES foreign_scenes.cpp DEPS sp_core)
# The family's own checks (symmetry, ranges, direct and indirect light): a plain program.
sp_add_executable(test_foreign_scenes SOURCES test_foreign_scenes.cpp DEPS sp_foreign_scenes)
add_test(NAME core/foreign_scenes COMMAND test_foreign_scenes)
set_tests_properties(core/foreign_scenes PROPERTIES LABELS "core" TIMEOUT 300)
