# rasor_core: every algorithm and data type. No Qt here, ever.
file(GLOB_RECURSE RASOR_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB_RECURSE RASOR_CORE_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
# The checkout's path goes into one generated file, not into every unit's command line.
include(GNUInstallDirs)
set(RASOR_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/rasor)
set(RASOR_INSTALL_DATADIR ${RASOR_INSTALL_DATADIR} PARENT_SCOPE)
configure_file(common/build_info.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp @ONLY)
add_library(rasor_core STATIC ${RASOR_CORE_SOURCES} ${RASOR_CORE_HEADERS}
  ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp)
target_include_directories(rasor_core PUBLIC ${PROJECT_SOURCE_DIR} ${PCL_INCLUDE_DIRS})
target_compile_definitions(rasor_core PUBLIC ${PCL_DEFINITIONS}
  RASOR_VERSION="${PROJECT_VERSION}")
target_link_libraries(rasor_core PUBLIC ${PCL_LIBRARIES} Eigen3::Eigen nlohmann_json::nlohmann_json
  OpenMP::OpenMP_CXX SQLite::SQLite3 PNG::PNG ${OPENCV_ML_LIBRARY} ${OPENCV_CORE_LIBRARY} ${XGBOOST_LIBRARY})
# OpenCV's headers only where they are used: a flag on every unit would change every unit's
# command line (and miss every ccache entry).
set_source_files_properties(grouping/classifier.cpp selection/classifier.cpp ml/opencv_ml.cpp
  PROPERTIES INCLUDE_DIRECTORIES "${OPENCV_INCLUDE_DIR}")
target_compile_options(rasor_core PRIVATE -Wall -Wextra -Wno-unused-parameter)

# MPI is optional: without it `sweep --mpi` reports that this build has none. Its flags go to the
# one unit that uses it, so the other units compile (and hit ccache) the same with or without MPI.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  set_source_files_properties(experiments/sweep_mpi.cpp PROPERTIES COMPILE_DEFINITIONS RASOR_HAVE_MPI
    INCLUDE_DIRECTORIES "${MPI_CXX_INCLUDE_DIRS}")
  target_link_libraries(rasor_core PRIVATE ${MPI_CXX_LIBRARIES})
  message(STATUS "MPI found: distributed sweeps (sweep --mpi) enabled")
else()
  message(STATUS "MPI not found: sweep --mpi disabled")
endif()
