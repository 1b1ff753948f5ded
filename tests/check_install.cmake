# ctest check of the installation: installs this build into a temporary prefix and runs the
# installed rasor-cli from outside the source tree, so resources must come from PREFIX/share/rasor.
# With PACKAGE=ON it also builds the Debian package and inspects it with dpkg-deb.
set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR}/cwd)

function(run)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY ${WORK_DIR}/cwd RESULT_VARIABLE rc
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

function(require_file f)
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endfunction()

run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f bin/rasor bin/rasor-cli share/applications/rasor.desktop share/icons/hicolor/scalable/apps/rasor.svg
          share/rasor/scenes/tabletop/default.json share/rasor/resources/objects/PRINGLES.json
          share/rasor/resources/parameter-sets/cbs-generic-1.json)
  require_file(${prefix}/${f})
endforeach()
foreach(plugin librasor_charts_plugin.so librasor_pcl_baselines.so librasor_pcl_stages.so)
  file(GLOB_RECURSE found ${prefix}/${plugin})
  if(NOT found MATCHES "/rasor/${plugin}$")
    message(FATAL_ERROR "not installed: the plugin ${plugin} under ${prefix}/<libdir>/rasor (found: ${found})")
  endif()
endforeach()
if(EXISTS ${prefix}/share/rasor/resources/screenshots)
  message(FATAL_ERROR "README screenshots must not be installed")
endif()

# RASOR_HOME would override the lookup under test.
unset(ENV{RASOR_HOME})
run(${prefix}/bin/rasor-cli --version)
if(NOT out MATCHES "resources: ${prefix}/share/rasor")
  message(FATAL_ERROR "installed rasor-cli does not use its installed resources: ${out}")
endif()
run(${prefix}/bin/rasor-cli info ${prefix}/share/rasor/scenes/tabletop/default.json)
run(${prefix}/bin/rasor-cli segment -a cbs -i ${prefix}/share/rasor/scenes/tabletop/default.json -o seg.pcd)
# lccp with PCL's supervoxels comes from the installed PCL stage plugin (its own are in the library).
run(${prefix}/bin/rasor-cli segment -a lccp -s supervoxels=pcl -i ${prefix}/share/rasor/scenes/tabletop/default.json -o lccp.pcd)
require_file(${WORK_DIR}/cwd/seg.pcd)
# A baseline comes from the installed PCL baseline plugin.
run(${prefix}/bin/rasor-cli bench -i seg.pcd -a pcl-euclidean -r 1 -q)
if(NOT out MATCHES "pcl-euclidean")
  message(FATAL_ERROR "installed bench did not run pcl-euclidean: ${out}")
endif()
# The grouping model comes from the resources in use too (not from the build's source tree): a
# RASOR_HOME copy with a truncated model must fail, naming that file.
require_file(${prefix}/share/rasor/resources/models/grouping-default.rgm)
run(${prefix}/bin/rasor-cli segment -a grouping -i ${prefix}/share/rasor/scenes/tabletop/default.json -o grouping.pcd)
file(COPY ${prefix}/share/rasor/resources DESTINATION ${WORK_DIR}/home)
file(READ ${prefix}/share/rasor/resources/models/grouping-default.rgm head LIMIT 64 HEX)
file(WRITE ${WORK_DIR}/home/resources/models/grouping-default.rgm "${head}")
execute_process(COMMAND ${CMAKE_COMMAND} -E env RASOR_HOME=${WORK_DIR}/home
                        ${prefix}/bin/rasor-cli segment -a grouping -i ${prefix}/share/rasor/scenes/tabletop/default.json -o bad.pcd
                WORKING_DIRECTORY ${WORK_DIR}/cwd RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "home/resources/models/grouping-default.rgm")
  message(FATAL_ERROR "a damaged grouping model under RASOR_HOME was not reported (rc ${rc}):\n${err}")
endif()
message(STATUS "installed into ${prefix}; info and segment ran from ${WORK_DIR}/cwd")

if(PACKAGE)
  run(cpack --config ${BUILD_DIR}/CPackConfig.cmake -B ${WORK_DIR}/package)
  file(GLOB debs ${WORK_DIR}/package/rasor_*.deb)
  list(LENGTH debs n)
  if(NOT n EQUAL 1)
    message(FATAL_ERROR "expected one rasor_*.deb, found: ${debs}")
  endif()
  run(dpkg-deb --info ${debs})
  foreach(dep libpcl libqt6widgets6 libvtk9)
    if(NOT out MATCHES "Depends:[^\n]*${dep}")
      message(FATAL_ERROR "package does not depend on ${dep}:\n${out}")
    endif()
  endforeach()
  run(dpkg-deb --contents ${debs})
  foreach(f ./usr/bin/rasor ./usr/bin/rasor-cli ./usr/share/applications/rasor.desktop
            ./usr/share/man/man1/rasor-cli.1.gz ./usr/share/man/man1/rasor.1.gz
            ./usr/share/rasor/scenes/tabletop/default.json
            ./usr/share/doc/rasor/copyright ./usr/share/doc/rasor/changelog.gz)
    string(REPLACE "." "\\." re "${f}")
    if(NOT out MATCHES " ${re}\n")
      message(FATAL_ERROR "package lacks ${f}")
    endif()
  endforeach()
  message(STATUS "package ${debs} checked")
endif()
