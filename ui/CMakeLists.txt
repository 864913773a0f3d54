# The settings, sidecar and run record codec (Qt Core only, without widgets; fuzzed in tests/fuzz).
sp_add_library(sp_ui_codec SOURCES session/session_settings.cpp session/run_record.cpp DEPS sp_core_source Qt6::Core)

# The Qt Widgets layer: the lab GUI's views and the Qt-free controllers they drive.
sp_add_library(sp_ui
  SOURCES
    plots/curve_plot.cpp
    common/job_worker.cpp
    common/flow_layout.cpp
    common/metatypes.cpp
    session/tensor_session.cpp
    image/palette.cpp
    image/tone_map.cpp
    image/image_view.cpp
    acquisition/acquisition_session.cpp
    acquisition/level_table_model.cpp
    acquisition/error_chart.cpp
    acquisition/levels_view.cpp
    acquisition/source_form.cpp
    acquisition/method_form.cpp
    acquisition/run_status_view.cpp
    acquisition/acquisition_panel.cpp
    acquisition/resume_offer.cpp
    acquisition/setup_checklist.cpp
    acquisition/setup_checklist_dialog.cpp
    preview/preview_controller.cpp
    preview/preview_patterns.cpp
    preview/histogram_widget.cpp
    preview/preview_panel.cpp
    hierarchy/hierarchy_analysis.cpp
    hierarchy/level_bars.cpp
    hierarchy/hierarchy_view.cpp
    relight/light_pattern.cpp
    relight/relight_renderer.cpp
    relight/pattern_image.cpp
    relight/relight_bars.cpp
    relight/relight_view.cpp
    validation/validation_text.cpp
    validation/validation_result.cpp
    validation/run_validation_panel.cpp
    validation/validation_view.cpp
    devices/devices_panel.cpp
    devices/rig_measurement.cpp
    devices/device_lease.cpp
    calibration/photon_transfer_chart.cpp
    calibration/device_setup_dialog.cpp
    calibration/calibration_wizard.cpp
    main_window.cpp
    screenshot_tour.cpp
  DEPS sp_ui_codec sp_core_source Qt6::Widgets Qt6::Charts)
set_target_properties(sp_ui PROPERTIES AUTOMOC ON)
# The hardware layer's cameras in the devices panel, when it is part of the build.
if(TARGET sp_hw)
  target_link_libraries(sp_ui PUBLIC sp_hw)
  target_compile_definitions(sp_ui PRIVATE SP_UI_HAVE_HW)
  # The live preview of a hardware camera and its projector output.
  target_sources(sp_ui PRIVATE preview/device_preview.cpp preview/preview_projector.cpp)
endif()
