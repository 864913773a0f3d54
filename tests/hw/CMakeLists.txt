# Tests of the hardware layer. Names: hw/<test>. The x11 ones start their own two-screen Xvfb;
# the GigE Vision one starts Aravis' fake camera on 127.0.0.1, which takes one camera at a
# time (hence the resource lock).
# tsan: the frame stream (latest frame wins) runs a thread of its own (tsan preset).
sp_add_test(hw camera_core SOURCES test_camera_core.cpp DEPS sp_hw LABELS tsan)
sp_add_test(hw aravis_fake SOURCES test_aravis_fake.cpp DEPS sp_hw TIMEOUT 120)
sp_add_test(hw aravis_gige SOURCES test_aravis_gige.cpp DEPS sp_hw TIMEOUT 180)
set_tests_properties(hw/aravis_gige PROPERTIES RESOURCE_LOCK gige_vision_loopback)
sp_add_test(hw virtual_rig SOURCES test_virtual_rig.cpp DEPS sp_hw TIMEOUT 180)
sp_add_test(hw screen_projector SOURCES test_screen_projector.cpp DEPS sp_hw LABELS x11 TIMEOUT 120)
sp_add_test(hw loopback SOURCES test_loopback.cpp DEPS sp_hw LABELS x11 TIMEOUT 120)
sp_add_test(hw device_raw_rig SOURCES test_device_raw_rig.cpp DEPS sp_hw sp_calib TIMEOUT 180)
