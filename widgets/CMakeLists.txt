# rasor_charts: paper-style sweep charts (Qt Charts + Qt SVG, no VTK), so rasor-cli can export
# them headless without linking the 3-D widgets.
set(CMAKE_AUTOMOC ON)
set(RASOR_CHARTS_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/charts/sweep_charts.cpp ${CMAKE_CURRENT_SOURCE_DIR}/charts/sweep_charts.h)
add_library(rasor_charts STATIC ${RASOR_CHARTS_SOURCES})
target_compile_options(rasor_charts PRIVATE ${RASOR_WARNING_FLAGS})
target_link_libraries(rasor_charts PUBLIC rasor_core Qt6::Core Qt6::Gui Qt6::Widgets Qt6::Charts Qt6::Svg)

# The same charts as a plugin for rasor-cli (charts_plugin.h), which loads it only to draw
# charts and links no Qt itself. The plugin links Qt but no core library: the few core functions
# the charts call resolve against rasor-cli, which exports the rasor:: symbols for it.
add_library(rasor_charts_plugin MODULE ${RASOR_CHARTS_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/charts/charts_plugin.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/charts/charts_plugin.h)
target_compile_options(rasor_charts_plugin PRIVATE ${RASOR_WARNING_FLAGS})
target_include_directories(rasor_charts_plugin PRIVATE $<TARGET_PROPERTY:rasor_common,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(rasor_charts_plugin PRIVATE $<TARGET_PROPERTY:rasor_common,INTERFACE_COMPILE_DEFINITIONS>)
target_link_libraries(rasor_charts_plugin PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json
  Qt6::Core Qt6::Gui Qt6::Widgets Qt6::Charts Qt6::Svg)
set_target_properties(rasor_charts_plugin PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RASOR_BUILD_PLUGINDIR})

# rasor_widgets: Qt 6 widgets, models and workers; the 3-D view drives VTK through QOpenGLWidget.
file(GLOB_RECURSE RASOR_WIDGETS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB_RECURSE RASOR_WIDGETS_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
list(FILTER RASOR_WIDGETS_SOURCES EXCLUDE REGEX "/charts/")
list(FILTER RASOR_WIDGETS_HEADERS EXCLUDE REGEX "/charts/")
add_library(rasor_widgets STATIC ${RASOR_WIDGETS_SOURCES} ${RASOR_WIDGETS_HEADERS})
target_compile_options(rasor_widgets PRIVATE ${RASOR_WARNING_FLAGS})
rasor_pch(rasor_widgets ${RASOR_PCH_WIDGETS})  # its moc unit too (the moc of every widget)
target_link_libraries(rasor_widgets PUBLIC rasor_core rasor_charts
  Qt6::Core Qt6::Gui Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets Qt6::Charts Qt6::Svg Qt6::Concurrent
  ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS rasor_widgets MODULES ${VTK_LIBRARIES})
rasor_moc_own_includes(rasor_charts rasor_charts_plugin rasor_widgets)
