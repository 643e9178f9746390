# One small main per executable; all logic lives in lib/. The six tools, each from the source of
# its name (- as _), and one name for them: scripts/reproduce.sh builds `ridesense_tools` (what
# its stages run; tests and benchmarks are scripts/test.sh's).
set(RIDESENSE_TOOLS mbsim fitmodel tuneq ekf-run observability evaluate)
set(RIDESENSE_TOOLS ${RIDESENSE_TOOLS} PARENT_SCOPE)
add_custom_target(ridesense_tools)
foreach(tool ${RIDESENSE_TOOLS})
  string(REPLACE "-" "_" source ${tool})
  add_executable(${tool} ${source}.cpp)
  target_link_libraries(${tool} PRIVATE ridesense::pipeline CLI11::CLI11)
  add_dependencies(ridesense_tools ${tool})
endforeach()

# run_main() and the other shared command-line handling (cli_common.h).
ridesense_add_test(run_main_test test/run_main_test.cpp LIBS ridesense::pipeline CLI11::CLI11)
if(RIDESENSE_BUILD_TESTS)
  target_include_directories(run_main_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
