# rasor_widgets: Qt 6 widgets, models and workers; the 3-D view drives VTK through QOpenGLWidget.
set(CMAKE_AUTOMOC ON)
file(GLOB_RECURSE RASOR_WIDGETS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB_RECURSE RASOR_WIDGETS_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
add_library(rasor_widgets STATIC ${RASOR_WIDGETS_SOURCES} ${RASOR_WIDGETS_HEADERS})
target_link_libraries(rasor_widgets PUBLIC rasor_core
  Qt6::Core Qt6::Gui Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets Qt6::Charts Qt6::Svg Qt6::Concurrent
  ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS rasor_widgets MODULES ${VTK_LIBRARIES})
