# Precompiled headers (issue 13, build time). Each set below is built once, by its owner target,
# and reused (REUSE_FROM) by every target compiled with the same flags: the core modules, the
# fuzz harnesses and rasor-cli share the core set; the Qt Test executables of core/realdata/cli
# share one, the widget and render tests another; rasor_widgets has its own. GCC rejects a PCH
# whose flags or macros differ (CMake adds -Winvalid-pch, so a rejected one shows as a warning)
# and then compiles the headers the usual way: a wrong reuse is slow, never wrong.
# Only external headers go in: a RASOR header in a PCH would rebuild every unit on each edit.
# -DRASOR_PCH=OFF builds without them (each unit still includes what it uses).
option(RASOR_PCH "Precompiled headers for the heavy external includes (PCL, Eigen, json, Qt)" ON)

set(RASOR_PCH_STD <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdio> <cstring>
  <filesystem> <fstream> <functional> <iostream> <limits> <map> <memory> <mutex> <numeric>
  <optional> <set> <sstream> <string> <unordered_map> <utility> <vector>)
# The shared point types (core/common/point_types.h) pull PCL's point types, Eigen and boost into
# most units; json is in about half of them.
set(RASOR_PCH_CORE ${RASOR_PCH_STD} <Eigen/Core> <Eigen/Geometry> <Eigen/Eigenvalues>
  <pcl/point_cloud.h> <pcl/point_types.h> <nlohmann/json.hpp>)
set(RASOR_PCH_TEST_CORE ${RASOR_PCH_CORE} <QtTest>)
# VTK is in one unit (cloud_view.cpp), Qt Charts in two: not worth a place in every widget unit.
set(RASOR_PCH_WIDGETS ${RASOR_PCH_CORE} <QtCore> <QtGui> <QtWidgets>)
set(RASOR_PCH_TEST_WIDGETS ${RASOR_PCH_WIDGETS} <QtTest>)

# rasor_pch(TARGET HEADERS...): TARGET builds its own PCH of HEADERS.
function(rasor_pch target)
  if(NOT RASOR_PCH)
    return()
  endif()
  target_precompile_headers(${target} PRIVATE ${ARGN})
  rasor_pch_ccache(${target})
endfunction()

# rasor_pch_reuse(TARGET OWNER): TARGET compiles against OWNER's PCH (same flags).
function(rasor_pch_reuse target owner)
  if(NOT RASOR_PCH)
    return()
  endif()
  set_target_properties(${target} PROPERTIES PRECOMPILE_HEADERS_REUSE_FROM ${owner})
  rasor_pch_ccache(${target})
endfunction()

# ccache hashes the PCH a unit uses only if GCC names it in the preprocessed output.
function(rasor_pch_ccache target)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANG_AND_ID:CXX,GNU>:-fpch-preprocess>)
  rasor_pch_skip_moc(${target})
endfunction()

# AUTOMOC's mocs_compilation.cpp of a target whose sources include their own .moc is empty:
# loading a PCH of a few hundred MB for it costs more than it saves.
function(rasor_pch_skip_moc target)
  get_target_property(automoc ${target} AUTOMOC)
  get_target_property(empty_moc ${target} RASOR_EMPTY_MOCS)
  if(automoc AND empty_moc)
    get_target_property(bindir ${target} BINARY_DIR)
    set_source_files_properties(${bindir}/${target}_autogen/mocs_compilation.cpp
      TARGET_DIRECTORY ${target} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
  endif()
endfunction()
