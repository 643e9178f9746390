# Corpus replay of the fuzz targets (docs/testing.md, "Sanitizers"): every fuzz/<name>_fuzz.cpp
# linked with replay_main.cpp instead of libFuzzer, so any compiler builds it; in a sanitized
# build (RIDESENSE_SANITIZE, where this is on by default) they run under ASan + UBSan.
#
#   fuzz_replay_<name>   test: the target on fuzz/corpus/<name>/ and the shipped files
#                        scripts/fuzz.sh seeds it with (configs/, scenarios/; models/ is not
#                        committed), label `sanitize` and `fuzz`
#   fuzz_make_seeds      test (fixture of the HDF5 targets): writes table.h5 and reference.h5
#                        into fuzz_seeds/ with the real writer, as scripts/fuzz.sh does
#
# Not with RIDESENSE_FUZZ (that build has the libFuzzer targets themselves).
include(${PROJECT_SOURCE_DIR}/fuzz/targets.cmake)

set(fuzz_dir ${PROJECT_SOURCE_DIR}/fuzz)
set(seed_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz_seeds)
set(scratch_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scratch)  # TMPDIR of the HDF5 targets
file(MAKE_DIRECTORY ${seed_dir} ${scratch_dir})

add_executable(fuzz_make_seeds ${fuzz_dir}/make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE ridesense::io)
set_property(GLOBAL APPEND PROPERTY RIDESENSE_SANITIZE_SUBSET_TARGETS fuzz_make_seeds)
add_test(NAME fuzz_make_seeds
  COMMAND fuzz_make_seeds ${PROJECT_SOURCE_DIR}/configs/vehicle.yaml
          ${PROJECT_SOURCE_DIR}/configs/sensors.yaml ${seed_dir})
set_tests_properties(fuzz_make_seeds PROPERTIES
  FIXTURES_SETUP fuzz_seeds LABELS "sanitize;fuzz" TIMEOUT 300)

# The shipped files of each target, as in scripts/fuzz.sh (seed_corpus).
set(shipped_vehicle_config ${PROJECT_SOURCE_DIR}/configs/vehicle.yaml
                           ${PROJECT_SOURCE_DIR}/configs/vehicle_tangential.yaml)
set(shipped_sensors_config ${PROJECT_SOURCE_DIR}/configs/sensors.yaml)
file(GLOB shipped_scenarios_config ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
set(shipped_paper_tables ${PROJECT_SOURCE_DIR}/configs/paper_tables.yaml)
set(shipped_hdf5_reader ${seed_dir}/table.h5 ${seed_dir}/reference.h5)
set(shipped_reference_file ${shipped_hdf5_reader})

foreach(name ${ridesense_fuzz_targets})
  add_executable(fuzz_replay_${name} ${fuzz_dir}/${name}_fuzz.cpp replay_main.cpp)
  target_include_directories(fuzz_replay_${name} PRIVATE ${fuzz_dir})
  target_link_libraries(fuzz_replay_${name} PRIVATE ridesense::io HDF5::HDF5)
  set_property(GLOBAL APPEND PROPERTY RIDESENSE_SANITIZE_SUBSET_TARGETS fuzz_replay_${name})

  set(inputs ${shipped_${name}})
  if(IS_DIRECTORY ${fuzz_dir}/corpus/${name})
    list(PREPEND inputs ${fuzz_dir}/corpus/${name})
  endif()
  add_test(NAME fuzz_replay_${name} COMMAND fuzz_replay_${name} ${inputs})
  set_tests_properties(fuzz_replay_${name} PROPERTIES
    LABELS "sanitize;fuzz" TIMEOUT 300 ENVIRONMENT "TMPDIR=${scratch_dir}")
  if(name STREQUAL "hdf5_reader" OR name STREQUAL "reference_file")
    set_tests_properties(fuzz_replay_${name} PROPERTIES FIXTURES_REQUIRED fuzz_seeds)
  endif()
endforeach()
