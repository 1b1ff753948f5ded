set(CMAKE_AUTOMOC ON)
add_executable(rasor rasor/main.cpp)
target_link_libraries(rasor PRIVATE rasor_widgets)

file(GLOB RASOR_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rasor-cli/*.cpp)
add_executable(rasor-cli ${RASOR_CLI_SOURCES})
# No Qt and no VTK on the command line's link: charts come from the chart plugin
# (widgets/charts/charts_plugin.h), loaded by `analyze` only. --as-needed drops the libraries the
# used objects do not call (the OpenNI2 grabber's pcl_io among them), so every start pays only for
# what segmenting needs. The rasor:: symbols are exported for the plugin.
target_link_libraries(rasor-cli PRIVATE rasor_core CLI11::CLI11 ${CMAKE_DL_LIBS})
target_link_options(rasor-cli PRIVATE LINKER:--as-needed
  "LINKER:--export-dynamic-symbol=_ZN5rasor*" "LINKER:--export-dynamic-symbol=_ZNK5rasor*"
  "LINKER:--export-dynamic-symbol=_ZT?N5rasor*")
add_dependencies(rasor-cli rasor_charts_plugin rasor_pcl_baselines)
set_target_properties(rasor-cli PROPERTIES RASOR_EMPTY_MOCS ON)  # no Qt: its moc unit is empty
rasor_pch_reuse(rasor-cli rasor_common)
target_compile_options(rasor PRIVATE ${RASOR_WARNING_FLAGS})
target_compile_options(rasor-cli PRIVATE ${RASOR_WARNING_FLAGS})
