cmake_minimum_required(VERSION 3.18)
project(ridesense VERSION 0.1.0 LANGUAGES C CXX)

# ridesense: virtual sensing of vehicle ride (ISA Transactions 172 (2026) 83-104).
# One CMake target per lib/ folder, lowest layer first: math; vehicle; multibody, reduced;
# reduced_fit, estimation; evaluation, fileio; io; pipeline; then apps. Which layer may include
# and link which is the layer table of docs/architecture.md, checked by the test layers_check
# (tests/layers/check_layers.py).

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(RIDESENSE_BUILD_TESTS "Build the test suite" ON)
option(RIDESENSE_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(RIDESENSE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RIDESENSE_NATIVE "Optimise for this machine's CPU (-march=native; binaries are not portable)" OFF)
option(RIDESENSE_FUZZ_REPLAY "Build the fuzz targets with a replay main() and test them on the fuzz corpora (any compiler; default: on in a sanitized build)" ${RIDESENSE_SANITIZE})
option(RIDESENSE_FUZZ "Build the libFuzzer targets of fuzz/ (Clang only; instruments the libraries: use a separate build folder, see scripts/fuzz.sh)" OFF)
# Off in a fuzz build: fuzz/ adds instrumentation flags to some libraries only, and a precompiled
# header must be made with the flags of the files that use it.
if(RIDESENSE_FUZZ)
  set(ridesense_pch_default OFF)
else()
  set(ridesense_pch_default ON)
endif()
option(RIDESENSE_PCH "Precompile the common headers (Eigen, yaml-cpp, CLI11, standard library) once for the libraries and once for the tools (cmake/build_time.cmake; shortens the build, same binaries' results)" ${ridesense_pch_default})

add_compile_options(-Wall -Wextra -Wpedantic)
if(RIDESENSE_NATIVE)
  add_compile_options(-march=native)
endif()
if(RIDESENSE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)

if(RIDESENSE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(RIDESENSE_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# The sanitized subset that CI runs (docs/testing.md, "Sanitizers"): the tests of these layers
# get the ctest label `sanitize`, as do the fuzz corpus replays (fuzz/replay/), and the target
# ridesense_sanitize_subset builds only them (scripts/test.sh --sanitize-subset).
set(RIDESENSE_SANITIZE_SUBSET_LAYERS math reduced reduced_fit estimation fileio io)

# ridesense_add_test(<name> <source> LIBS <targets...> [LABELS <labels...>]): one gtest
# executable per *_test.cpp.
function(ridesense_add_test name source)
  cmake_parse_arguments(ARG "" "" "LIBS;LABELS" ${ARGN})
  if(NOT RIDESENSE_BUILD_TESTS)
    return()
  endif()
  set(label_property)
  if(ARG_LABELS)
    set(label_property LABELS "${ARG_LABELS}")
  endif()
  if("sanitize" IN_LIST ARG_LABELS)
    set_property(GLOBAL APPEND PROPERTY RIDESENSE_SANITIZE_SUBSET_TARGETS ${name})
  endif()
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    RIDESENSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RIDESENSE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "RIDESENSE_SOURCE_DIR=${PROJECT_SOURCE_DIR}" ${label_property})
endfunction()

# ridesense_add_tests_in(<folder> LIBS ...): every test/*_test.cpp of a lib folder.
function(ridesense_add_tests_in folder)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB test_sources CONFIGURE_DEPENDS ${folder}/test/*_test.cpp)
  get_filename_component(layer ${folder} NAME)
  set(labels)
  if(layer IN_LIST RIDESENSE_SANITIZE_SUBSET_LAYERS)
    set(labels sanitize)
  endif()
  foreach(source ${test_sources})
    get_filename_component(stem ${source} NAME_WE)
    ridesense_add_test(${stem} ${source} LIBS ${ARG_LIBS} LABELS ${labels})
  endforeach()
endfunction()

include(cmake/build_time.cmake)
set(ridesense_layers math vehicle multibody reduced reduced_fit estimation evaluation comfort fileio io pipeline)
foreach(layer ${ridesense_layers})
  add_subdirectory(lib/${layer})
  ridesense_use_pch(lib ridesense_${layer})
endforeach()
# The slowest sources of the longest chain of layers first (cmake/build_time.cmake).
ridesense_compile_first(ridesense_estimation observability.cpp ekf.cpp)
ridesense_compile_first(ridesense_multibody vehicle_model.cpp corner_kinematics.cpp)
ridesense_compile_first(ridesense_io tuning_file.cpp config_loader.cpp)
ridesense_compile_first(ridesense_pipeline generate.cpp report.cpp)
add_subdirectory(apps)
ridesense_use_pch(exe ${RIDESENSE_TOOLS})
if(RIDESENSE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
add_subdirectory(tests)
if(RIDESENSE_FUZZ)
  add_subdirectory(fuzz)
elseif(RIDESENSE_FUZZ_REPLAY AND RIDESENSE_BUILD_TESTS)
  add_subdirectory(fuzz/replay)
endif()

if(RIDESENSE_BUILD_TESTS)
  get_property(subset_targets GLOBAL PROPERTY RIDESENSE_SANITIZE_SUBSET_TARGETS)
  add_custom_target(ridesense_sanitize_subset)
  add_dependencies(ridesense_sanitize_subset ${subset_targets})
endif()
