# Helper functions that apply the same warnings, include root and naming everywhere.

# Warnings for every first-party target.
function(sp_apply_warnings target)
  target_compile_options(${target} PRIVATE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
      -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference
      -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough>
    # GCC 12 reports a false use-after-free inside Eigen's aligned realloc (Eigen/src/Core/util/Memory.h).
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_GREATER_EQUAL:$<CXX_COMPILER_VERSION>,12>>:-Wno-use-after-free>)
endfunction()

# sp_add_library(NAME SOURCES ... [DEPS ...]): a static library rooted at the repository root,
# so that includes read "core/engine/engine.h".
function(sp_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  sp_apply_warnings(${name})
endfunction()

# sp_add_executable(NAME SOURCES ... [DEPS ...])
function(sp_add_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  sp_apply_warnings(${name})
endfunction()

# sp_add_test(MODULE NAME SOURCES ... [DEPS ...] [LABELS ...] [TIMEOUT s]): a Qt Test executable
# registered with CTest as MODULE/NAME, so that `ctest -R core/` runs one layer.
function(sp_add_test module name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  set(target test_${module}_${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE Qt6::Test ${ARG_DEPS})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(${target} PROPERTIES AUTOMOC ON)
  sp_apply_warnings(${target})
  add_test(NAME ${module}/${name} COMMAND ${target})
  # tests_LABEL builds every test of that label (the sanitizer presets build only theirs).
  foreach(label ${module} ${ARG_LABELS})
    if(NOT TARGET tests_${label})
      add_custom_target(tests_${label})
    endif()
    add_dependencies(tests_${label} ${target})
  endforeach()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set_tests_properties(${module}/${name} PROPERTIES
    LABELS "${module};${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
    # A Qt Test skip (QSKIP, "SKIP   : Class::test() reason") is reported as skipped, not passed.
    SKIP_REGULAR_EXPRESSION "SKIP   : "
    ENVIRONMENT "QT_QPA_PLATFORM=offscreen;SP_SOURCE_DIR=${PROJECT_SOURCE_DIR};SP_BINARY_DIR=${PROJECT_BINARY_DIR}")
endfunction()

# sp_add_fuzzer(NAME SOURCES ... [DEPS ...] [DICT file]): a libFuzzer target fuzz_NAME whose seed
# corpus is tests/fuzz/corpus/NAME, registered with CTest as fuzz/NAME (label "fuzz"). The test
# replays the corpus, then mutates it for SP_FUZZ_SECONDS (30 by default); new inputs go to a
# scratch corpus in the build tree, and a crashing input to fuzz/NAME-crash-* there.
set(SP_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz/ test mutates its corpus")
function(sp_add_fuzzer name)
  cmake_parse_arguments(ARG "" "DICT" "SOURCES;DEPS" ${ARGN})
  set(target fuzz_${name})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  sp_apply_warnings(${target})
  if(NOT TARGET tests_fuzz)
    add_custom_target(tests_fuzz)
  endif()
  add_dependencies(tests_fuzz ${target})
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch/${name})
  file(MAKE_DIRECTORY ${scratch})
  set(args -max_total_time=${SP_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2560 -malloc_limit_mb=256
      -print_final_stats=1
      -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${name}-)
  if(ARG_DICT)
    list(APPEND args -dict=${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DICT})
  endif()
  add_test(NAME fuzz/${name} COMMAND ${target} ${args} ${scratch} ${seeds})
  math(EXPR timeout "${SP_FUZZ_SECONDS} + 300")
  set_tests_properties(fuzz/${name} PROPERTIES LABELS "fuzz" TIMEOUT ${timeout}
    ENVIRONMENT "QT_QPA_PLATFORM=offscreen;ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/sanitizers/lsan.supp:print_suppressions=0")
endfunction()
