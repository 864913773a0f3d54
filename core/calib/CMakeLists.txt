# Calibration of the coaxial rig and the mirror array: Gray-code correspondence, view
# segmentation, the ray space, the symmetry check, the projector response, the calibration
# file and the calibrated measurement. Qt-free (Eigen; nlohmann_json for the file).
sp_add_library(sp_calib
  SOURCES
    homography.cpp
    raw_rig.cpp
    view_regions.cpp
    gray_code.cpp
    phase_shift.cpp
    calibration.cpp
    calibration_file.cpp
    exposure_step.cpp
    noise_step.cpp
    alignment_step.cpp
    correspondence_step.cpp
    segmentation_step.cpp
    ray_space_step.cpp
    symmetry_step.cpp
    response_step.cpp
    calibration_session.cpp
    calibrated_measurement.cpp
  DEPS sp_core sp_core_sensor sp_core_io nlohmann_json::nlohmann_json)

# The mirror-array rig model (raw projector and camera over a virtual-lab ray-space scene), on
# which the calibration is tested against known ground truth.
sp_add_library(sp_lab_mirror SOURCES mirror_rig.cpp DEPS sp_lab sp_calib)
