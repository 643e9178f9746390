# End-to-end tests of the command-line tools: one bash script per test in tests/cli/, run as
#   bash tests/cli/<name>.sh <path to mbsim> <repository root>
# and registered as ctest `cli_<name>` (label `cli`). tests/cli/common.sh holds their shared
# helpers and is not a test. A script exits 0 (pass), 77 (skipped: a dependency such as
# /usr/bin/python3 + h5py is missing) or anything else (fail). See docs/testing.md.
if(NOT RIDESENSE_BUILD_TESTS)
  return()
endif()

set(ridesense_cli_tests
  help
  bad_inputs
  catalogue
  generate_smoke
  interrupt
  ekf_interrupt
  determinism
  solver_fault
  concurrent_generate
  static_kinematics
  perturb
  plot
  plot_estimates
  sweeps
  evaluate
  scores
)

# The sanitized binaries run several times slower: cli_determinism and cli_ekf_interrupt took
# over 120 s under ASan on the 2-core machine while another build ran.
if(RIDESENSE_SANITIZE)
  set(ridesense_cli_timeout 600)
else()
  set(ridesense_cli_timeout 120)
endif()

foreach(name ${ridesense_cli_tests})
  add_test(NAME cli_${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/${name}.sh $<TARGET_FILE:mbsim> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_${name} PROPERTIES
    TIMEOUT ${ridesense_cli_timeout}
    SKIP_RETURN_CODE 77
    LABELS cli)
endforeach()

# Stored-answer regression (tests/regression/, docs/testing.md "Test tooling"): the chain on
# scenarios/smoke.yaml against tests/regression/smoke_answers.txt, called like a cli test. Label
# `regression`, not `sanitize`: it needs every app (the sanitized subset builds none).
add_test(NAME regression_smoke
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/regression/smoke.sh $<TARGET_FILE:mbsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(regression_smoke PROPERTIES
  TIMEOUT ${ridesense_cli_timeout}
  SKIP_RETURN_CODE 77
  LABELS regression)

# The layer test (docs/architecture.md, "Layers"; docs/testing.md): the includes of lib/ and
# apps/ and the link lines of lib/*/CMakeLists.txt against the layer table of
# docs/architecture.md, and the checker itself on small trees with known faults. Python 3
# standard library only.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME layers_check
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME layers_check_self_test
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.py --self-test)
set_tests_properties(layers_check layers_check_self_test PROPERTIES LABELS layers TIMEOUT 60)

# The sweeps' remote mode with a stand-in for ssh (tests/remote/, docs/sweeps.md).
add_subdirectory(remote)
