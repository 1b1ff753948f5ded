# rasor_charts: paper-style sweep charts (Qt Charts + Qt SVG, no VTK), so rasor-cli can export
# them headless without linking the 3-D widgets.
set(CMAKE_AUTOMOC ON)
file(GLOB RASOR_CHARTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/charts/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/charts/*.h)
add_library(rasor_charts STATIC ${RASOR_CHARTS_SOURCES})
target_compile_options(rasor_charts PRIVATE ${RASOR_WARNING_FLAGS})
target_link_libraries(rasor_charts PUBLIC rasor_core Qt6::Core Qt6::Gui Qt6::Widgets Qt6::Charts Qt6::Svg)

# rasor_widgets: Qt 6 widgets, models and workers; the 3-D view drives VTK through QOpenGLWidget.
file(GLOB_RECURSE RASOR_WIDGETS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB_RECURSE RASOR_WIDGETS_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
list(FILTER RASOR_WIDGETS_SOURCES EXCLUDE REGEX "/charts/")
list(FILTER RASOR_WIDGETS_HEADERS EXCLUDE REGEX "/charts/")
add_library(rasor_widgets STATIC ${RASOR_WIDGETS_SOURCES} ${RASOR_WIDGETS_HEADERS})
target_compile_options(rasor_widgets PRIVATE ${RASOR_WARNING_FLAGS})
target_link_libraries(rasor_widgets PUBLIC rasor_core rasor_charts
  Qt6::Core Qt6::Gui Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets Qt6::Charts Qt6::Svg Qt6::Concurrent
  ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS rasor_widgets MODULES ${VTK_LIBRARIES})
