# What to measure, for the GUI and the command line: a SourceSpec (a built-in scene, a .npy
# transport, a calibration of the mirror-array rig) and the one builder of its measurements.
sp_add_library(sp_core_source
  SOURCES source_spec_json.cpp acquisition_source.cpp view_layout.cpp
  DEPS sp_lab sp_calib sp_lab_mirror sp_core_io nlohmann_json::nlohmann_json)
