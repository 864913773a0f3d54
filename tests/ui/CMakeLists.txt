# Tests of the ui layer (widgets offscreen, QApplication mains). Names: ui/<test>.
sp_add_test(ui level_model SOURCES test_level_model.cpp DEPS sp_ui)
sp_add_test(ui acquisition_panel SOURCES test_acquisition_panel.cpp DEPS sp_ui)
sp_add_test(ui relight SOURCES test_relight.cpp DEPS sp_ui)
sp_add_test(ui hierarchy SOURCES test_hierarchy.cpp DEPS sp_ui)
sp_add_test(ui views SOURCES test_views.cpp DEPS sp_ui)

# The screenshot script under Xvfb: every view's PNG is written and none is blank.
add_test(NAME ui/screenshots
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_screenshots.sh
                 ${PROJECT_SOURCE_DIR}/tools/screenshots.sh $<TARGET_FILE:symphoto>
                 ${PROJECT_BINARY_DIR}/test-scratch/ui_screenshots)
set_tests_properties(ui/screenshots PROPERTIES LABELS "ui;x11" TIMEOUT 900)
