# Installation layout and the Debian package (`make package`).
#   PREFIX/bin/rasor, rasor-cli
#   PREFIX/share/rasor/{resources,scenes}        found at run time by rasor::resourceRoot()
#   PREFIX/share/applications/rasor.desktop, share/icons/hicolor/scalable/apps/rasor.svg
#   PREFIX/share/man/man1/rasor{,-cli}.1.gz       generated from each program's --help by help2man
#   PREFIX/share/doc/rasor/{copyright,changelog.gz}
include(GNUInstallDirs)

install(TARGETS rasor rasor-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS rasor_charts_plugin rasor_pcl_baselines rasor_pcl_stages LIBRARY DESTINATION ${RASOR_INSTALL_PLUGINDIR})
# The README pictures are documentation of the repository, not run-time data.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources ${PROJECT_SOURCE_DIR}/scenes
        DESTINATION ${RASOR_INSTALL_DATADIR}
        PATTERN screenshots EXCLUDE PATTERN "*.py" EXCLUDE)
install(FILES ${PROJECT_SOURCE_DIR}/packaging/rasor.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES ${PROJECT_SOURCE_DIR}/packaging/rasor.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
install(FILES ${PROJECT_SOURCE_DIR}/packaging/copyright DESTINATION ${CMAKE_INSTALL_DOCDIR})

# Debian policy wants a man page per program and a changelog in the doc folder.
find_program(HELP2MAN help2man)
if(HELP2MAN)
  set(RASOR_MAN_DIR ${CMAKE_BINARY_DIR}/man)
  set(RASOR_MAN_rasor-cli_NAME "segment and recognise objects in RGB-D point clouds")
  set(RASOR_MAN_rasor_NAME "GUI for adaptive segmentation and object recognition in RGB-D point clouds")
  set(RASOR_MAN_PAGES)
  foreach(program rasor-cli rasor)
    set(page ${RASOR_MAN_DIR}/${program}.1)
    # rasor answers --help and --version before it needs a display; offscreen is a safety net.
    add_custom_command(OUTPUT ${page}.gz
      COMMAND ${CMAKE_COMMAND} -E make_directory ${RASOR_MAN_DIR}
      COMMAND ${CMAKE_COMMAND} -E env QT_QPA_PLATFORM=offscreen
              ${HELP2MAN} --no-info --no-discard-stderr --section=1
              --name=${RASOR_MAN_${program}_NAME} --output=${page} $<TARGET_FILE:${program}>
      COMMAND gzip -n -9 -f ${page}
      DEPENDS ${program} VERBATIM)
    list(APPEND RASOR_MAN_PAGES ${page}.gz)
  endforeach()
  add_custom_target(rasor_man ALL DEPENDS ${RASOR_MAN_PAGES})
  install(FILES ${RASOR_MAN_PAGES} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
else()
  message(STATUS "help2man not found: no man pages")
endif()

set(RASOR_CHANGELOG ${CMAKE_BINARY_DIR}/packaging/changelog.gz)
add_custom_command(OUTPUT ${RASOR_CHANGELOG}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/packaging
  COMMAND sh -c "gzip -n -9 -c '${PROJECT_SOURCE_DIR}/packaging/changelog' > '${RASOR_CHANGELOG}'"
  DEPENDS ${PROJECT_SOURCE_DIR}/packaging/changelog VERBATIM)
add_custom_target(rasor_changelog ALL DEPENDS ${RASOR_CHANGELOG})
install(FILES ${RASOR_CHANGELOG} DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME rasor)
set(CPACK_PACKAGE_VENDOR "The RASOR developers")
set(CPACK_PACKAGE_CONTACT "The RASOR developers <rasor-dev@example.org>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "adaptive segmentation and object recognition for RGB-D point clouds")
# CPack puts the summary first and indents these lines itself.
set(CPACK_PACKAGE_DESCRIPTION "RASOR segments Kinect-style RGB-D point clouds with several heterogeneous
algorithms and parameter sets, recognises objects with Viewpoint Feature
Histograms, scores segmentations and runs parameter sweeps. It ships the GUI
(rasor) and the command-line tool (rasor-cli).")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Dependencies come from the Debian packages the binaries actually link (dpkg-shlibdeps).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The render path needs Mesa's drivers at run time, which no linked library names.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libgl1-mesa-dri")
set(CPACK_STRIP_FILES ON)
set(CPACK_SOURCE_IGNORE_FILES "/build.*/;/\\\\.git/")
include(CPack)
