# Calibration against the mirror-array rig model's ground truth. Names: core/calib_<test>.
sp_add_test(core calib_steps SOURCES test_calibration.cpp DEPS sp_calib sp_lab_mirror TIMEOUT 300)
sp_add_test(core calib_file SOURCES test_calibration_file.cpp DEPS sp_calib sp_lab_mirror TIMEOUT 300)
sp_add_test(core calib_acquisition SOURCES test_calibrated_acquisition.cpp DEPS sp_calib sp_lab_mirror
            TIMEOUT 300)
