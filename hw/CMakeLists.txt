# The hardware layer: cameras (Aravis, the virtual lab, a screen grab), projectors (a screen
# window, the virtual lab) and the rig behind core's measurement interface. Qt Gui for the
# projector window and the screen grab, no Widgets. Aravis is wrapped in one Qt-free file
# (camera/aravis_camera.cpp): its GLib headers clash with Qt's `signals` macro.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
# core and imgproc only: highgui would drag Qt 5 in.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)

sp_add_library(sp_hw
  SOURCES
    camera/pixel_format.cpp
    camera/frame.cpp
    camera/raw_conversion.cpp
    camera/demosaic.cpp
    camera/frame_stream.cpp
    camera/camera.cpp
    camera/aravis_camera.cpp
    camera/virtual_camera.cpp
    camera/screen_grab_camera.cpp
    projector/projector.cpp
    projector/virtual_projector.cpp
    projector/screen_projector.cpp
    screen/gui_thread.cpp
    screen/screens.cpp
    rig/pixel_map.cpp
    rig/rig.cpp
    rig/rig_reconnector.cpp
    rig/rig_setup.cpp
    rig/loopback.cpp
    rig/device_raw_rig.cpp
  DEPS sp_lab sp_core_io sp_calib Qt6::Gui PkgConfig::ARAVIS ${OpenCV_LIBS})
target_include_directories(sp_hw SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
