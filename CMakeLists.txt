cmake_minimum_required(VERSION 3.25)
# C is needed because Debian's VTK links MPI::MPI_C.
project(rasor VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
# Debian's PCL is compiled as C++14, where every PCL type with PCL_MAKE_ALIGNED_OPERATOR_NEW
# (PointCloud, Supervoxel, ...) has Eigen's class operator new / delete (malloc / free). In C++17
# Eigen drops them, so a shared_ptr disposer instantiated in a RASOR unit, which the dynamic
# linker prefers over the library's copy, freed PCL's allocations through the global operator
# delete (valgrind: thousands of mismatched free/delete per LCCP run; ASan:
# alloc-dealloc-mismatch). Telling Eigen there is no C++17 over-alignment gives every unit the
# same operators as the library. Alignment stays right: RASOR has no type aligned beyond 16 bytes.
add_compile_definitions(EIGEN_HAS_CXX17_OVERALIGN=0)
# Warnings on every RASOR target (core modules, widgets, app, tests). Unused parameters are
# allowed: overrides of the segmenter, sink and Qt interfaces take arguments they do not need.
set(RASOR_WARNING_FLAGS -Wall -Wextra -Wno-unused-parameter)

# ccache, told to cache the units that use a precompiled header (cmake/Pch.cmake, ccache's
# "PRECOMPILED HEADERS"): the PCH is made during the build just before its users
# (include_file_mtime/ctime), and ccache cannot see through it which macros or __TIME__ the
# headers use (pch_defines, time_macros). A launcher given on the command line
# (-DCMAKE_CXX_COMPILER_LAUNCHER=...) is kept.
find_program(CCACHE_PROGRAM ccache)
find_program(RASOR_ENV_PROGRAM env)
if(CCACHE_PROGRAM AND RASOR_ENV_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(rasor_ccache ${RASOR_ENV_PROGRAM}
    CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${rasor_ccache})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${rasor_ccache})
endif()
include(cmake/Pch.cmake)

# Linker: lld (Debian's `lld`, scripts/install-deps.sh) links the 70-odd executables and plugins,
# each with the core archives, PCL, Qt and VTK, several times faster than GNU ld.
# -DRASOR_LINKER= (empty) keeps the compiler's default; gold also works (-DRASOR_LINKER=gold).
set(RASOR_LINKER lld CACHE STRING "Linker for -fuse-ld= (lld, gold, bfd; empty: the compiler's default)")
if(RASOR_LINKER)
  include(CheckLinkerFlag)
  check_linker_flag(CXX -fuse-ld=${RASOR_LINKER} RASOR_HAVE_LINKER_${RASOR_LINKER})
  if(RASOR_HAVE_LINKER_${RASOR_LINKER})
    add_link_options(-fuse-ld=${RASOR_LINKER})
  else()
    message(WARNING "-fuse-ld=${RASOR_LINKER} does not link here: using the default linker")
  endif()
endif()

# --- Dependencies -----------------------------------------------------------------------------
# Order matters: Qt 6 first, then VTK with explicit rendering components, then PCL with VTK
# lookups disabled. PCL's config otherwise re-finds VTK including GUISupportQt, which drags
# Qt 5 targets into the link and overwrites VTK_LIBRARIES.
find_package(Qt6 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Charts Svg Test Concurrent)
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonMath CommonTransforms
  FiltersCore FiltersGeneral FiltersSources
  InteractionStyle InteractionWidgets
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation RenderingLabel
  IOImage)
set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search filters features
  sample_consensus segmentation surface octree)
unset(CMAKE_DISABLE_FIND_PACKAGE_VTK)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(SQLite3 REQUIRED)
# Pair classifiers of the learned grouping (core/grouping): OpenCV's ml module and XGBoost.
# Debian splits OpenCV per module and ships OpenCVConfig.cmake only with the full libopencv-dev
# (every module, hundreds of MB), so the two libraries RASOR needs are found directly.
find_library(OPENCV_CORE_LIBRARY NAMES opencv_core REQUIRED)
find_library(OPENCV_ML_LIBRARY NAMES opencv_ml REQUIRED)
find_path(OPENCV_INCLUDE_DIR opencv2/ml.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(XGBOOST_LIBRARY NAMES xgboost REQUIRED)
find_path(XGBOOST_INCLUDE_DIR xgboost/c_api.h REQUIRED)
find_package(PNG REQUIRED)
include(cmake/Moc.cmake)

enable_testing()

add_subdirectory(core)
add_subdirectory(widgets)
add_subdirectory(app)
add_subdirectory(tests)
include(cmake/Install.cmake)
