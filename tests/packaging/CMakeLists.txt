# The Debian package: built with CPack from this tree, unpacked into a scratch root and run from
# there (tests/packaging/test_package.sh). Needs the executables, the man pages and the
# changelog built (the default target builds them).
add_test(NAME packaging/deb
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_package.sh ${CMAKE_CPACK_COMMAND} ${PROJECT_BINARY_DIR})
set_tests_properties(packaging/deb PROPERTIES LABELS "packaging" TIMEOUT 600)
