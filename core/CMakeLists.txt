# rasor_core: every algorithm and data type. No Qt here, ever.
file(GLOB_RECURSE RASOR_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB_RECURSE RASOR_CORE_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
# The checkout's path goes into one generated file, not into every unit's command line.
configure_file(common/build_info.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp @ONLY)
add_library(rasor_core STATIC ${RASOR_CORE_SOURCES} ${RASOR_CORE_HEADERS}
  ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp)
target_include_directories(rasor_core PUBLIC ${PROJECT_SOURCE_DIR} ${PCL_INCLUDE_DIRS})
target_compile_definitions(rasor_core PUBLIC ${PCL_DEFINITIONS}
  RASOR_VERSION="${PROJECT_VERSION}")
target_link_libraries(rasor_core PUBLIC ${PCL_LIBRARIES} Eigen3::Eigen nlohmann_json::nlohmann_json
  OpenMP::OpenMP_CXX SQLite::SQLite3 ${OPENCV_ML_LIBRARY} ${OPENCV_CORE_LIBRARY} ${XGBOOST_LIBRARY})
# OpenCV's headers only where they are used: a flag on every unit would change every unit's
# command line (and miss every ccache entry).
set_source_files_properties(grouping/classifier.cpp PROPERTIES INCLUDE_DIRECTORIES "${OPENCV_INCLUDE_DIR}")
target_compile_options(rasor_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
