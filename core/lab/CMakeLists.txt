# The virtual lab: simulated scenes (exact, implicit light transport) behind the measurement
# interface. GLM does the geometry (Debian's libglm-dev ships the glm::glm CONFIG target).
find_package(glm CONFIG REQUIRED)

# Scenes: geometry, rays, optics, textures and the symmetric transport operator.
set(SP_LAB_SCENE_SOURCES
  textures.cpp
  scene_geometry.cpp
  ray_rig.cpp
  optics.cpp
  scene_options.cpp
  surface_transport.cpp
  scenes.cpp
  scene_transport.cpp)

# The virtual lab device (over the sensor models of core/sensor): camera_sources.cmake sets
# SP_LAB_CAMERA_SOURCES.
include(${CMAKE_CURRENT_SOURCE_DIR}/camera_sources.cmake)

# The stability suite: stiff, extreme and invalid cases run through the lab.
set(SP_LAB_SUITE_SOURCES stability_suite.cpp)

sp_add_library(sp_lab
  SOURCES ${SP_LAB_SCENE_SOURCES} ${SP_LAB_CAMERA_SOURCES} ${SP_LAB_SUITE_SOURCES}
  DEPS sp_core sp_core_sensor sp_core_io glm::glm)

