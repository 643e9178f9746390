# libFuzzer targets of the loaders of lib/io (docs/testing.md, "Fuzzing"). Only with Clang:
#   cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DRIDESENSE_FUZZ=ON
# or simply scripts/fuzz.sh, which configures, builds and runs them all.
#
# Every target checks one contract: any input either loads or throws the loader's documented
# error type (io::ConfigError for the YAML files, io::Hdf5Error for the HDF5 files, one line
# each) - never another exception, a crash, a leak, undefined behaviour or a hang.
#
# The libraries the loaders are made of (math ... fileio, io) are instrumented here too (coverage for
# libFuzzer, AddressSanitizer, UndefinedBehaviorSanitizer): so everything that links them in
# this build tree, tests and tools included, is a sanitizer build. Use a separate build folder.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR
    "RIDESENSE_FUZZ=ON needs Clang for libFuzzer (-fsanitize=fuzzer), but the C++ compiler is "
    "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER} and the C compiler ${CMAKE_C_COMPILER_ID}. "
    "Configure a fresh build folder with -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "
    "(scripts/fuzz.sh does), or leave RIDESENSE_FUZZ OFF.")
endif()

set(RIDESENSE_FUZZ_SANITIZERS "address,undefined" CACHE STRING
    "Sanitizers of the fuzz build (besides libFuzzer's coverage)")
set(ridesense_fuzz_compile_options
  -fsanitize=fuzzer-no-link,${RIDESENSE_FUZZ_SANITIZERS}
  -fno-sanitize-recover=all -fno-omit-frame-pointer -g)

foreach(lib ridesense_math ridesense_vehicle ridesense_multibody ridesense_reduced
            ridesense_estimation ridesense_fileio ridesense_io)
  if(TARGET ${lib})
    target_compile_options(${lib} PRIVATE ${ridesense_fuzz_compile_options})
    target_link_options(${lib} INTERFACE -fsanitize=${RIDESENSE_FUZZ_SANITIZERS})
  endif()
endforeach()

# fuzz_<name> from <name>_fuzz.cpp.
include(${CMAKE_CURRENT_SOURCE_DIR}/targets.cmake)
foreach(name ${ridesense_fuzz_targets})
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_compile_options(fuzz_${name} PRIVATE
    -fsanitize=fuzzer,${RIDESENSE_FUZZ_SANITIZERS} -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,${RIDESENSE_FUZZ_SANITIZERS})
  target_link_libraries(fuzz_${name} PRIVATE ridesense::io HDF5::HDF5)
endforeach()

# Writes the HDF5 seeds (a small table file and a short reference file) at fuzzing time, so
# that no binary seed needs to be committed: fuzz_make_seeds <vehicle.yaml> <sensors.yaml> <out dir>
add_executable(fuzz_make_seeds make_seeds.cpp)
target_compile_options(fuzz_make_seeds PRIVATE -fsanitize=${RIDESENSE_FUZZ_SANITIZERS} -g)
target_link_options(fuzz_make_seeds PRIVATE -fsanitize=${RIDESENSE_FUZZ_SANITIZERS})
target_link_libraries(fuzz_make_seeds PRIVATE ridesense::io)

add_custom_target(ridesense_fuzz DEPENDS fuzz_make_seeds)
foreach(name ${ridesense_fuzz_targets})
  add_dependencies(ridesense_fuzz fuzz_${name})
endforeach()
