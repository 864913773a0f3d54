# Benchmarks: programs that print figures (not registered with CTest).
sp_add_executable(engine_bench SOURCES engine_bench.cpp DEPS sp_lab)
sp_add_executable(scene_bench SOURCES scene_bench.cpp DEPS sp_lab)
sp_add_executable(relight_bench SOURCES relight_bench.cpp DEPS sp_ui)
sp_add_executable(foreign_bench SOURCES foreign_bench.cpp DEPS sp_core sp_foreign_scenes)
sp_add_executable(validation_bench SOURCES validation_bench.cpp DEPS sp_core sp_foreign_scenes)
