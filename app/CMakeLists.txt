set(CMAKE_AUTOMOC ON)
add_executable(rasor rasor/main.cpp)
target_link_libraries(rasor PRIVATE rasor_widgets)

file(GLOB RASOR_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rasor-cli/*.cpp)
add_executable(rasor-cli ${RASOR_CLI_SOURCES})
target_link_libraries(rasor-cli PRIVATE rasor_core rasor_charts CLI11::CLI11 VTK::IOImage)
target_compile_options(rasor PRIVATE ${RASOR_WARNING_FLAGS})
target_compile_options(rasor-cli PRIVATE ${RASOR_WARNING_FLAGS})
