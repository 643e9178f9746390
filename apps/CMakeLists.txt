# One small main per executable; all logic lives in lib/.
add_executable(mbsim mbsim.cpp)
target_link_libraries(mbsim PRIVATE ridesense::pipeline CLI11::CLI11)
add_executable(fitmodel fitmodel.cpp)
target_link_libraries(fitmodel PRIVATE ridesense::pipeline CLI11::CLI11)
add_executable(tuneq tuneq.cpp)
target_link_libraries(tuneq PRIVATE ridesense::pipeline CLI11::CLI11)
add_executable(ekf-run ekf_run.cpp)
target_link_libraries(ekf-run PRIVATE ridesense::pipeline CLI11::CLI11)
add_executable(observability observability.cpp)
target_link_libraries(observability PRIVATE ridesense::pipeline CLI11::CLI11)
add_executable(evaluate evaluate.cpp)
target_link_libraries(evaluate PRIVATE ridesense::pipeline CLI11::CLI11)

# The six tools, one name for them: scripts/reproduce.sh builds `ridesense_tools` (what its stages
# run; tests and benchmarks are scripts/test.sh's).
set(RIDESENSE_TOOLS mbsim fitmodel tuneq ekf-run observability evaluate)
set(RIDESENSE_TOOLS ${RIDESENSE_TOOLS} PARENT_SCOPE)
add_custom_target(ridesense_tools)
add_dependencies(ridesense_tools ${RIDESENSE_TOOLS})

# run_main() and the other shared command-line handling (cli_common.h).
ridesense_add_test(run_main_test test/run_main_test.cpp LIBS ridesense::pipeline CLI11::CLI11)
if(RIDESENSE_BUILD_TESTS)
  target_include_directories(run_main_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
