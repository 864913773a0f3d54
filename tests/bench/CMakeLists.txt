# Benchmarks: programs that print figures (not registered with CTest).
sp_add_executable(engine_bench SOURCES engine_bench.cpp DEPS sp_lab)
sp_add_executable(scene_bench SOURCES scene_bench.cpp DEPS sp_lab)
sp_add_executable(relight_bench SOURCES relight_bench.cpp DEPS sp_ui)
sp_add_executable(foreign_bench SOURCES foreign_bench.cpp DEPS sp_core sp_foreign_scenes)
sp_add_executable(validation_bench SOURCES validation_bench.cpp DEPS sp_core sp_foreign_scenes)
sp_add_executable(ablation_bench SOURCES ablation_bench.cpp DEPS sp_lab)

# Smoke runs (label bench): the foreign-family benchmarks, ablation_bench and relight_bench once each at a tiny
# size, to their last line. They check no figure.
add_test(NAME bench/foreign_bench COMMAND foreign_bench --size 16x16 --members 2 --validate 4 --decompose 1)
set_tests_properties(bench/foreign_bench PROPERTIES LABELS bench TIMEOUT 120
  PASS_REGULAR_EXPRESSION "point error by leaf: pixel [0-9.]+%.*validation estimate against truth")
add_test(NAME bench/validation_bench COMMAND validation_bench --size 16x16 --members 1 --seeds 2)
set_tests_properties(bench/validation_bench PROPERTIES LABELS bench TIMEOUT 120
  PASS_REGULAR_EXPRESSION "\nall +\\|")
add_test(NAME bench/ablation_bench COMMAND ablation_bench --size 12x12 --scenes groove-textured,book)
set_tests_properties(bench/ablation_bench PROPERTIES LABELS bench TIMEOUT 120
  PASS_REGULAR_EXPRESSION "book.*unlit child when needed +[0-9]+")
add_test(NAME bench/relight_bench COMMAND relight_bench --size 24x24 --updates 20)
set_tests_properties(bench/relight_bench PROPERTIES LABELS bench TIMEOUT 120
  PASS_REGULAR_EXPRESSION "bandwidth bound.*submit -> frame back")
