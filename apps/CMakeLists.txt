# One small main per executable; all logic lives in lib/.
add_executable(mbsim mbsim.cpp)
target_link_libraries(mbsim PRIVATE ridesense::pipeline CLI11::CLI11)
add_executable(fitmodel fitmodel.cpp)
target_link_libraries(fitmodel PRIVATE ridesense::pipeline CLI11::CLI11)
