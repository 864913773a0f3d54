# The Debian package, built by CPack from the install rules (`./symphoto package`, or `cpack`
# in a build directory). Included at the end of the top-level CMakeLists.txt.
#
# Depends is computed by dpkg-shlibdeps from the executables' shared libraries. That already
# names libqt6gui6, the package that ships the xcb and offscreen platform plugins the GUI and
# `symphoto-cli loopback` load at run time (tests/packaging checks it is there).

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ${PROJECT_NAME})
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "symphoto developers")
set(CPACK_PACKAGE_CONTACT "symphoto developers <dev@symphoto.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "measure and relight the light transport of real scenes")
# The extended description, wrapped for `apt show` (CPack indents each line; an empty line
# becomes the " ." paragraph separator).
set(CPACK_PACKAGE_DESCRIPTION [[
symphoto measures the light transport matrix of a scene by symmetric
photography: a coaxial projector and camera light the scene with patterns
and photograph it. The matrix is symmetric and data-sparse, so it is
measured hierarchically with far fewer patterns than one per projector
pixel, and the result relights the scene under any pattern.

This package holds the lab GUI (symphoto) and the command-line tool
(symphoto-cli): a virtual lab of simulated scenes with a noisy HDR camera
model; symmetric photography, dual photography, brute force and Lanczos
acquisition; relighting, scene export and benchmarks. Cameras are found
through Aravis (GigE Vision, USB3 Vision).]])
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# arv-tool-0.8 lists and configures GenICam cameras; Xvfb gives `loopback` two screens on a
# machine without a second display.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "aravis-tools-cli")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "xvfb")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

# Only the binary package: no source package target.
set(CPACK_SOURCE_GENERATOR "")

include(CPack)
