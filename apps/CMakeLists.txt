# One small main per executable; all logic lives in lib/.
add_executable(mbsim mbsim.cpp)
target_link_libraries(mbsim PRIVATE ridesense::pipeline CLI11::CLI11)
add_executable(fitmodel fitmodel.cpp)
target_link_libraries(fitmodel PRIVATE ridesense::pipeline CLI11::CLI11)
add_executable(tuneq tuneq.cpp)
target_link_libraries(tuneq PRIVATE ridesense::pipeline CLI11::CLI11)
add_executable(ekf-run ekf_run.cpp)
target_link_libraries(ekf-run PRIVATE ridesense::pipeline CLI11::CLI11)
