# core/: one static library per module (folder), rasor_<module>, linking exactly the modules its
# line in core/modules.txt names (as PCL's SUBSYS_DEPS do), so the table the ctest `layering`
# checks for includes is also the link graph. rasor_core links them all for app/, widgets/ and
# tests/. No Qt here, ever.
include(GNUInstallDirs)
set(RASOR_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/rasor)
set(RASOR_INSTALL_DATADIR ${RASOR_INSTALL_DATADIR} PARENT_SCOPE)
# Run-time plugins (core/common/plugin.h): built into one folder of the build tree and
# installed under the multiarch library folder where there is one (Debian: lib/x86_64-linux-gnu/rasor,
# private libraries that need no ldconfig).
if(CMAKE_LIBRARY_ARCHITECTURE)
  set(RASOR_INSTALL_PLUGINDIR lib/${CMAKE_LIBRARY_ARCHITECTURE}/rasor)
else()
  set(RASOR_INSTALL_PLUGINDIR ${CMAKE_INSTALL_LIBDIR}/rasor)
endif()
set(RASOR_INSTALL_PLUGINDIR ${RASOR_INSTALL_PLUGINDIR} PARENT_SCOPE)
set(RASOR_BUILD_PLUGINDIR ${CMAKE_BINARY_DIR}/plugins)
set(RASOR_BUILD_PLUGINDIR ${RASOR_BUILD_PLUGINDIR} PARENT_SCOPE)
# The checkout's path goes into one generated file, not into every unit's command line.
configure_file(common/build_info.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp @ONLY)

# --- The module table -------------------------------------------------------------------------
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/modules.txt)
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/modules.txt rasor_module_lines)
set(RASOR_MODULES)
foreach(line IN LISTS rasor_module_lines)
  string(REGEX REPLACE "#.*" "" line "${line}")
  string(STRIP "${line}" line)
  if(line STREQUAL "")
    continue()
  endif()
  if(NOT line MATCHES "^([a-z_]+):(.*)$")
    message(FATAL_ERROR "core/modules.txt: '${line}' is no 'module: modules it may include' line")
  endif()
  set(module ${CMAKE_MATCH_1})
  string(STRIP "${CMAKE_MATCH_2}" deps)
  separate_arguments(deps UNIX_COMMAND "${deps}")
  list(APPEND RASOR_MODULES ${module})
  set(RASOR_MODULE_DEPS_${module} ${deps})
endforeach()

set(RASOR_MODULES ${RASOR_MODULES} PARENT_SCOPE)  # for the ctest module_links (tests/)

foreach(module IN LISTS RASOR_MODULES)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.h)
  list(FILTER sources EXCLUDE REGEX "/(experiments/pcl_baselines|geometry/pcl_stages_plugin)\\.cpp$")  # plugins, below
  add_library(rasor_${module} STATIC ${sources})
  target_compile_options(rasor_${module} PRIVATE ${RASOR_WARNING_FLAGS})
  foreach(dep IN LISTS RASOR_MODULE_DEPS_${module})
    target_link_libraries(rasor_${module} PUBLIC rasor_${dep})
  endforeach()
endforeach()

# A module whose registration lives in a static initializer (an algorithm of a module above
# core/segmentation, the scene-description reader of synth): a static library drops an object
# nobody references, so every link of the module asks for the object's anchor symbol.
function(rasor_keep_linked module symbol)
  target_link_options(rasor_${module} INTERFACE "LINKER:--undefined=${symbol}")
endfunction()
rasor_keep_linked(synth rasor_link_scene_description_reader)
rasor_keep_linked(grouping rasor_link_grouping_segmenter)
rasor_keep_linked(selection rasor_link_auto_segmenter)

# --- What every module compiles with ----------------------------------------------------------
target_sources(rasor_common PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp)
# PCL's include folders and definitions come first on every unit, as before the split (from here,
# not from io, so that the units above io compile with the same command lines and hit the ccache).
target_include_directories(rasor_common PUBLIC ${PROJECT_SOURCE_DIR} ${PCL_INCLUDE_DIRS})
target_compile_definitions(rasor_common PUBLIC ${PCL_DEFINITIONS} RASOR_VERSION="${PROJECT_VERSION}")
# The shared point types (common/point_types.h) are PCL point clouds: pcl_common goes with them.
target_link_libraries(rasor_common PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
  ${PCL_COMMON_LIBRARIES})

# One precompiled header for every module (cmake/Pch.cmake): they compile with the same flags.
# Loading it costs about a second (360 MB, mostly PCL's point types), more than the units that
# include neither PCL nor json take without it (0.3 s for common/error.cpp): those skip it.
rasor_pch(rasor_common ${RASOR_PCH_CORE})
if(RASOR_PCH)
  set_source_files_properties(common/atomic_file.cpp common/base64.cpp common/error.cpp
    common/input_file.cpp common/memory.cpp common/plugin.cpp common/strings.cpp
    grouping/classifier.cpp io/pcd_codec.cpp io/ply_codec.cpp ml/opencv_ml.cpp ml/xgboost.cpp
    scoring/annotation_score.cpp scoring/hungarian.cpp scoring/metrics.cpp synth/kinect_model.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.cpp
    PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
endif()
foreach(module IN LISTS RASOR_MODULES)
  if(NOT module STREQUAL "common")
    rasor_pch_reuse(rasor_${module} rasor_common)
  endif()
endforeach()

# --- External libraries, linked where they are used -------------------------------------------
# PCL by component, as each module's own code uses it.
# PCD/PLY reading and writing is RASOR's own (io/pcd_codec.cpp, io/ply_codec.cpp): only the
# sensors (PCL's OpenNI2 grabber) link pcl_io. binary_compressed PCD is LZF, from Debian's
# liblzf, whose header goes to the one unit that uses it.
find_path(LZF_INCLUDE_DIR lzf.h PATH_SUFFIXES liblzf)
find_library(LZF_LIBRARY lzf)
if(NOT LZF_INCLUDE_DIR OR NOT LZF_LIBRARY)
  message(FATAL_ERROR "liblzf not found (lzf.h / liblzf.so): PCD binary_compressed needs it; "
    "install the Debian package liblzf-dev (scripts/install-deps.sh does)")
endif()
set_source_files_properties(io/pcd_codec.cpp PROPERTIES INCLUDE_DIRECTORIES "${LZF_INCLUDE_DIR}")
target_link_libraries(rasor_io PRIVATE PNG::PNG ${LZF_LIBRARY})
target_link_libraries(rasor_sensors PRIVATE ${PCL_IO_LIBRARIES})
target_link_libraries(rasor_experiments PRIVATE SQLite::SQLite3)
target_link_libraries(rasor_common PUBLIC ${CMAKE_DL_LIBS})  # common/plugin.cpp

# The PCL baselines of `bench` (experiments/baselines.h) are a plugin: PCL's surface module links
# VTK, and only `bench` needs it. Like the chart plugin it links no core library; the core
# functions it calls resolve against the program that loads it (rasor-cli exports them).
add_library(rasor_pcl_baselines MODULE experiments/pcl_baselines.cpp)
target_compile_options(rasor_pcl_baselines PRIVATE ${RASOR_WARNING_FLAGS})
target_include_directories(rasor_pcl_baselines PRIVATE $<TARGET_PROPERTY:rasor_common,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(rasor_pcl_baselines PRIVATE $<TARGET_PROPERTY:rasor_common,INTERFACE_COMPILE_DEFINITIONS>)
target_link_libraries(rasor_pcl_baselines PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
  ${PCL_SEGMENTATION_LIBRARIES} ${PCL_SURFACE_LIBRARIES} ${PCL_FILTERS_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES}
  ${PCL_SEARCH_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_COMMON_LIBRARIES})
set_target_properties(rasor_pcl_baselines PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RASOR_BUILD_PLUGINDIR})

# PCL's supervoxels + LCCP and VFH (geometry/pcl_stages.h) are a plugin too: pcl_segmentation and
# pcl_features cost about 60 ms of relocations at every process start. It uses PCL only, so every
# program (tests, GUI) can load it; anything that uses core/geometry waits for it to be built.
add_library(rasor_pcl_stages MODULE geometry/pcl_stages_plugin.cpp)
target_compile_options(rasor_pcl_stages PRIVATE ${RASOR_WARNING_FLAGS})
target_include_directories(rasor_pcl_stages PRIVATE $<TARGET_PROPERTY:rasor_common,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(rasor_pcl_stages PRIVATE $<TARGET_PROPERTY:rasor_common,INTERFACE_COMPILE_DEFINITIONS>)
target_link_libraries(rasor_pcl_stages PRIVATE Eigen3::Eigen OpenMP::OpenMP_CXX ${PCL_SEGMENTATION_LIBRARIES}
  ${PCL_FEATURES_LIBRARIES} ${PCL_SEARCH_LIBRARIES} ${PCL_OCTREE_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_COMMON_LIBRARIES})
set_target_properties(rasor_pcl_stages PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${RASOR_BUILD_PLUGINDIR})
add_dependencies(rasor_geometry rasor_pcl_stages)
target_link_libraries(rasor_ml PRIVATE ${OPENCV_ML_LIBRARY} ${OPENCV_CORE_LIBRARY} ${XGBOOST_LIBRARY})
# core/ml/opencv_ml.h includes OpenCV: its users link OpenCV themselves, and get its headers on
# their units only (a flag on every unit would change every unit's command line and miss every
# ccache entry).
target_link_libraries(rasor_grouping PRIVATE ${OPENCV_ML_LIBRARY} ${OPENCV_CORE_LIBRARY})
target_link_libraries(rasor_selection PRIVATE ${OPENCV_ML_LIBRARY} ${OPENCV_CORE_LIBRARY})
set_source_files_properties(grouping/classifier.cpp selection/classifier.cpp ml/opencv_ml.cpp
  PROPERTIES INCLUDE_DIRECTORIES "${OPENCV_INCLUDE_DIR}")

# MPI is optional: without it `sweep --mpi` reports that this build has none. Its flags go to the
# one unit that uses it, so the other units compile (and hit ccache) the same with or without MPI.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  # As system headers: Open MPI's C++ bindings do not compile clean under -Wextra.
  set(rasor_mpi_includes)
  foreach(dir IN LISTS MPI_CXX_INCLUDE_DIRS)
    list(APPEND rasor_mpi_includes -isystem ${dir})
  endforeach()
  set_source_files_properties(experiments/sweep_mpi.cpp PROPERTIES COMPILE_DEFINITIONS RASOR_HAVE_MPI
    COMPILE_OPTIONS "${rasor_mpi_includes}")
  target_link_libraries(rasor_experiments PRIVATE ${MPI_CXX_LIBRARIES})
  message(STATUS "MPI found: distributed sweeps (sweep --mpi) enabled")
else()
  message(STATUS "MPI not found: sweep --mpi disabled")
endif()


# --- Everything, for app/, widgets/ and tests/ --------------------------------------------------
add_library(rasor_core INTERFACE)
foreach(module IN LISTS RASOR_MODULES)
  target_link_libraries(rasor_core INTERFACE rasor_${module})
endforeach()
