# Every tests/<kind>/tst_*.cpp is one Qt Test executable registered with ctest.
#   core/      label core           (pure core, synthetic data)
#   realdata/  labels core;real-data (reads $RASOR_DATA, default ../shared/data)
#   cli/       label cli            (runs the rasor-cli binary)
#   widgets/   label widgets        (QT_QPA_PLATFORM=offscreen)
#   render/    label render         (under xvfb-run with the xcb platform, writes PNGs)
set(CMAKE_AUTOMOC ON)
set(RASOR_TEST_OUTPUT_DIR ${CMAKE_BINARY_DIR}/test-output)
file(MAKE_DIRECTORY ${RASOR_TEST_OUTPUT_DIR})
get_filename_component(RASOR_DEFAULT_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

function(rasor_add_tests kind labels)
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/tst_*.cpp)
  foreach(src ${tests})
    get_filename_component(name ${src} NAME_WE)
    set(target ${kind}_${name})
    add_executable(${target} ${src})
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${target} PRIVATE
      RASOR_DEFAULT_DATA="${RASOR_DEFAULT_DATA}"
      RASOR_TEST_OUTPUT_DIR="${RASOR_TEST_OUTPUT_DIR}"
      RASOR_CLI_PATH="$<TARGET_FILE:rasor-cli>")
    if(kind STREQUAL "widgets" OR kind STREQUAL "render")
      target_link_libraries(${target} PRIVATE rasor_widgets Qt6::Test)
    else()
      target_link_libraries(${target} PRIVATE rasor_core Qt6::Core Qt6::Test)
    endif()
    if(kind STREQUAL "cli")
      add_dependencies(${target} rasor-cli)
    endif()
    if(kind STREQUAL "render")
      add_test(NAME ${target} COMMAND xvfb-run -a -s "-screen 0 1280x800x24" $<TARGET_FILE:${target}>)
      set_tests_properties(${target} PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=xcb" RUN_SERIAL TRUE)
    else()
      add_test(NAME ${target} COMMAND ${target})
    endif()
    if(kind STREQUAL "widgets")
      set_tests_properties(${target} PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
    endif()
    set_tests_properties(${target} PROPERTIES LABELS "${labels}" TIMEOUT 900
      WORKING_DIRECTORY ${RASOR_TEST_OUTPUT_DIR})
  endforeach()
endfunction()

rasor_add_tests(core "core")
rasor_add_tests(realdata "core;real-data")
rasor_add_tests(cli "cli")
rasor_add_tests(widgets "widgets")
rasor_add_tests(render "render")

# The 3-D view must never link Qt 5 (Debian's VTK Qt module is built for it): check both the
# binaries and the generated build files, since --as-needed can hide a listed library from ldd.
add_test(NAME build_no_qt5 COMMAND ${CMAKE_COMMAND}
  -DBUILD_DIR=${CMAKE_BINARY_DIR}
  -DBINARIES=$<TARGET_FILE:rasor>\;$<TARGET_FILE:rasor-cli>
  -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_qt5.cmake)
set_tests_properties(build_no_qt5 PROPERTIES LABELS "core")
