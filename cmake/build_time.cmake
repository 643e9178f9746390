# Precompiled headers for the libraries and the tools (docs/performance.md, "Build time"); and the
# order in which the slowest sources start (ridesense_compile_first, at the end).
#
# The headers that nearly every translation unit parses (Eigen, yaml-cpp, CLI11 for the tools and
# the C++ standard library) are compiled once per build into two precompiled headers, each made
# by a small stand-in target that depends on nothing of ours, so it builds first, beside
# ridesense_math:
#   ridesense_pch_lib  (static library, -fPIC)  reused by every ridesense_<layer> library
#   ridesense_pch_exe  (executable, -fPIE)      reused by the six tools
# Two because GCC rejects (-Winvalid-pch, then parses the headers itself) a precompiled header
# made with other -fPIC/-fPIE settings or with a macro that the user does not define. A
# precompiled header changes what is parsed, not the arithmetic: the objects differ only in the
# order their functions are emitted and in the mangled names of a few lambdas, and the tools'
# outputs are byte-identical with and without (checked with cmp, docs/performance.md). No source of lib/
# defines a macro before its includes that the headers below read (EIGEN_* etc.); a source that
# does must not be in a target that reuses these.
#
# ridesense_use_pch(lib <target>...): the libraries; ridesense_use_pch(exe <target>...): the tools.

set(ridesense_pch_common_headers
  <algorithm> <array> <cmath> <cstddef> <cstdint> <functional> <limits> <map> <memory>
  <optional> <sstream> <stdexcept> <string> <utility> <vector>
  <Eigen/Core> <Eigen/Geometry> <Eigen/Cholesky>)

if(RIDESENSE_PCH)
  add_library(ridesense_pch_lib STATIC ${CMAKE_CURRENT_LIST_DIR}/pch_source_lib.cpp)
  target_link_libraries(ridesense_pch_lib PRIVATE Eigen3::Eigen yaml-cpp)
  target_precompile_headers(ridesense_pch_lib PRIVATE ${ridesense_pch_common_headers}
    <yaml-cpp/yaml.h>)

  add_executable(ridesense_pch_exe ${CMAKE_CURRENT_LIST_DIR}/pch_source_exe.cpp)
  target_link_libraries(ridesense_pch_exe PRIVATE Eigen3::Eigen CLI11::CLI11)
  target_precompile_headers(ridesense_pch_exe PRIVATE ${ridesense_pch_common_headers}
    <charconv> <exception> <iostream> <CLI/CLI.hpp>)
endif()

function(ridesense_use_pch kind)
  if(NOT kind MATCHES "^(lib|exe)$")
    message(FATAL_ERROR "ridesense_use_pch: kind must be lib or exe, got '${kind}'")
  endif()
  if(RIDESENSE_PCH)
    foreach(target ${ARGN})
      target_precompile_headers(${target} REUSE_FROM ridesense_pch_${kind})
    endforeach()
  endif()
endfunction()

# ridesense_compile_first(<target> <source>...): moves these sources of <target> to the front of
# its source list, so that the build starts its slowest translation units first. Make builds a
# target's objects in list order and the next layer's only after the whole target is built, so a
# slow file that starts last runs alone on one core at the end of its layer
# (lib/estimation/observability.cpp: ~50 CPU-s, SVDs and QR of fixed-capacity matrices). Only the
# order of compilation changes, not the objects nor the link order's result (static archives).
function(ridesense_compile_first target)
  get_target_property(dir ${target} SOURCE_DIR)
  get_target_property(sources ${target} SOURCES)
  set(first)
  foreach(name ${ARGN})
    set(path ${dir}/${name})
    if(NOT path IN_LIST sources)
      message(FATAL_ERROR "ridesense_compile_first: ${name} is not a source of ${target}")
    endif()
    list(REMOVE_ITEM sources ${path})
    list(APPEND first ${path})
  endforeach()
  set_property(TARGET ${target} PROPERTY SOURCES ${first} ${sources})
endfunction()
