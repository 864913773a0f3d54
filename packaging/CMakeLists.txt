# What a lab installs besides the two executables: the desktop entry, the icon, the AppStream
# metainfo, the man pages and the documentation. The executables' rules are in app/; the
# Debian package (CPack) is configured by packaging/deb.cmake from the top-level CMakeLists.
include(GNUInstallDirs)

# The AppStream component id: names the desktop file, the icon and the metainfo file.
set(SP_APP_ID org.symphoto.symphoto)

configure_file(symphoto.desktop.in ${CMAKE_CURRENT_BINARY_DIR}/${SP_APP_ID}.desktop @ONLY)
configure_file(symphoto.metainfo.xml.in ${CMAKE_CURRENT_BINARY_DIR}/${SP_APP_ID}.metainfo.xml @ONLY)

# Man pages and the changelog, gzipped as Debian wants them (-n: no name or time stamp, so the
# build is repeatable). The changelog's top entry must name the project's version
# (tests/packaging checks it).
find_program(SP_GZIP gzip REQUIRED)
set(man_pages)
foreach(page symphoto-cli.1 symphoto.1)
  configure_file(${page}.in ${CMAKE_CURRENT_BINARY_DIR}/${page} @ONLY)
  list(APPEND man_pages ${CMAKE_CURRENT_BINARY_DIR}/${page}.gz)
endforeach()
configure_file(changelog ${CMAKE_CURRENT_BINARY_DIR}/changelog COPYONLY)
foreach(file ${man_pages} ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz)
  string(REGEX REPLACE "\\.gz$" "" plain ${file})
  get_filename_component(name ${plain} NAME)
  add_custom_command(
    OUTPUT ${file}
    COMMAND ${SP_GZIP} -9nfk ${name}
    DEPENDS ${plain}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    COMMENT "Compressing ${name}")
endforeach()
add_custom_target(symphoto_compressed_docs ALL DEPENDS ${man_pages} ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz)

install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${SP_APP_ID}.desktop
        DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES ${PROJECT_SOURCE_DIR}/resources/symphoto.svg
        DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps
        RENAME ${SP_APP_ID}.svg)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${SP_APP_ID}.metainfo.xml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
install(FILES ${man_pages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

# Documentation: the guides side by side, with the images they link to (RESULTS.md links
# results/, USER_GUIDE.md links screenshots/).
set(doc_dir ${CMAKE_INSTALL_DATADIR}/doc/${PROJECT_NAME})
# Installed side by side, README's links into docs/ point beside it.
file(READ ${PROJECT_SOURCE_DIR}/README.md readme)
string(REPLACE "](docs/" "](" readme "${readme}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/README.md "${readme}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/README.md)
file(GLOB guides ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES
          ${CMAKE_CURRENT_BINARY_DIR}/README.md
          ${guides}
          copyright
          ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz
        DESTINATION ${doc_dir})
foreach(images results screenshots)
  if(EXISTS ${PROJECT_SOURCE_DIR}/docs/${images})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/${images}/ DESTINATION ${doc_dir}/${images}
            FILES_MATCHING PATTERN "*.png")
  endif()
endforeach()
