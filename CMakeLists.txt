cmake_minimum_required(VERSION 3.25)
project(symphoto VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Symmetric photography: hierarchical acquisition of light transport")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SymphotoHelpers)

# The libFuzzer targets (tests/fuzz, CTest label "fuzz"): clang only, as in the asan preset. Every
# first-party object then carries libFuzzer's coverage instrumentation.
option(SYMPHOTO_FUZZ "Build the libFuzzer targets of the file loaders (clang)" OFF)
if(SYMPHOTO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SYMPHOTO_FUZZ needs clang (libFuzzer); configure with the asan preset")
  endif()
  string(APPEND CMAKE_CXX_FLAGS " -fsanitize=fuzzer-no-link")
  string(APPEND CMAKE_C_FLAGS " -fsanitize=fuzzer-no-link")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets Charts Test)

enable_testing()

add_subdirectory(core)
add_subdirectory(hw)
add_subdirectory(ui)
add_subdirectory(app)
add_subdirectory(tests)

# Installing and the Debian package: resources, man pages and docs (the executables' rules are
# in app/), then CPack.
add_subdirectory(packaging)
include(packaging/deb.cmake)
