# libFuzzer targets of the file loaders (SYMPHOTO_FUZZ, the asan preset). Each is fuzz_NAME with
# its seed corpus in corpus/NAME, run by `ctest --preset asan -L fuzz` for SP_FUZZ_SECONDS each.
# Inputs that stand for several files cut them at "\n@@@@\n" (fuzz_util.h).
sp_add_fuzzer(npy SOURCES fuzz_npy.cpp DEPS sp_core_io DICT npy.dict)
sp_add_fuzzer(tensor SOURCES fuzz_tensor.cpp DEPS sp_core_io DICT tensor.dict)
sp_add_fuzzer(image SOURCES fuzz_image.cpp DEPS sp_core_io DICT image.dict)
sp_add_fuzzer(calibration SOURCES fuzz_calibration.cpp DEPS sp_calib DICT calibration.dict)
sp_add_fuzzer(journal SOURCES fuzz_journal.cpp DEPS sp_core_io DICT journal.dict)
sp_add_fuzzer(gui_sidecar SOURCES fuzz_gui_sidecar.cpp DEPS sp_ui_codec Qt6::Core DICT gui_sidecar.dict)

# Writes the valid seeds of every corpus with the project's own writers:
#   fuzz_make_seeds tests/fuzz/corpus
# (the damaged seeds and regression inputs are kept as committed).
sp_add_executable(fuzz_make_seeds SOURCES make_seeds.cpp
  DEPS sp_calib sp_core_io sp_ui_codec Qt6::Core)
target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR})
