set(CMAKE_AUTOMOC ON)
add_executable(rasor rasor/main.cpp)
target_link_libraries(rasor PRIVATE rasor_widgets)
rasor_moc_own_includes(rasor)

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
# Unity build in fixed groups of about four units (each unit parses CLI11 and the core headers,
# 8-12 s; a group of four about the cost of two). The groups keep apart the units that define a
# local class of the same name (StderrProgress: bench, crossval, select, train, train_grouping);
# a unit in no group compiles alone.
set_target_properties(rasor-cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
set(rasor_cli_unity_groups
  "bench analyze charts_loader evaluate"
  "crossval export_aslib info main"
  "select recognize render_png score"
  "train segment sweep synth"
  "train_grouping synth_turntable bench_recognition")
set(group 0)
foreach(units IN LISTS rasor_cli_unity_groups)
  separate_arguments(units)
  list(TRANSFORM units PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/rasor-cli/)
  list(TRANSFORM units APPEND .cpp)
  set_source_files_properties(${units} PROPERTIES UNITY_GROUP cli_${group})
  math(EXPR group "${group} + 1")
endforeach()
target_compile_options(rasor PRIVATE ${RASOR_WARNING_FLAGS})
target_compile_options(rasor-cli PRIVATE ${RASOR_WARNING_FLAGS})
