# Tests of the ui layer (widgets offscreen, QApplication mains). Names: ui/<test>.
sp_add_test(ui level_model SOURCES test_level_model.cpp DEPS sp_ui)
sp_add_test(ui acquisition_panel SOURCES test_acquisition_panel.cpp DEPS sp_ui)
# tsan: the relight renderer and the live preview run threads of their own (tsan preset).
sp_add_test(ui relight SOURCES test_relight.cpp DEPS sp_ui LABELS tsan)
sp_add_test(ui hierarchy SOURCES test_hierarchy.cpp DEPS sp_ui)
sp_add_test(ui views SOURCES test_views.cpp DEPS sp_ui LABELS tsan)
sp_add_test(ui validation SOURCES test_validation.cpp DEPS sp_ui)
sp_add_test(ui calibration_wizard SOURCES test_calibration_wizard.cpp DEPS sp_ui TIMEOUT 300)
# A damaged tensor, sidecar, calibration or pattern image: a warning box, and what was in use stays.
sp_add_test(ui bad_input SOURCES test_bad_input.cpp DEPS sp_ui TIMEOUT 300)
if(TARGET sp_hw)
  sp_add_test(ui rig_faults SOURCES test_rig_faults.cpp DEPS sp_ui sp_hw TIMEOUT 300)
  sp_add_test(ui calibrated_rig SOURCES test_calibrated_rig.cpp DEPS sp_ui sp_hw TIMEOUT 400)
  # The live preview on the fake GigE Vision camera (127.0.0.1, one at a time) and a second screen.
  sp_add_test(ui device_preview SOURCES test_device_preview.cpp DEPS sp_ui sp_hw LABELS x11 TIMEOUT 300)
  set_tests_properties(ui/device_preview PROPERTIES RESOURCE_LOCK gige_vision_loopback)
  # The set-up checklist before a capture on devices, and the Start it gates.
  sp_add_test(ui setup_checklist SOURCES test_setup_checklist.cpp DEPS sp_ui sp_hw TIMEOUT 300)
endif()

# The main window killed (SIGKILL) mid-run and started again: it resumes the run from its
# session to the uninterrupted run's tensor. gui_run_process is that window as a process.
add_executable(gui_run_process gui_run_process.cpp)
target_link_libraries(gui_run_process PRIVATE sp_ui)
target_include_directories(gui_run_process PRIVATE ${PROJECT_SOURCE_DIR})
sp_apply_warnings(gui_run_process)
sp_add_test(ui gui_resume SOURCES test_gui_resume.cpp DEPS sp_core_io TIMEOUT 600)
add_dependencies(test_ui_gui_resume gui_run_process)

# The main window on three X screens (its own Xvfb, 1366x768 to 1920x1080): it fits, nothing overlaps.
sp_add_test(ui window_fit SOURCES test_window_fit.cpp DEPS sp_ui LABELS x11 TIMEOUT 300)

# The screenshot script under Xvfb: every view's PNG is written and none is blank.
add_test(NAME ui/screenshots
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_screenshots.sh
                 ${PROJECT_SOURCE_DIR}/tools/screenshots.sh $<TARGET_FILE:symphoto>
                 ${PROJECT_BINARY_DIR}/test-scratch/ui_screenshots)
set_tests_properties(ui/screenshots PROPERTIES LABELS "ui;x11" TIMEOUT 900)
