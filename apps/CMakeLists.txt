# One small main per executable; all logic lives in lib/.
add_executable(mbsim mbsim.cpp)
target_link_libraries(mbsim PRIVATE ridesense::pipeline CLI11::CLI11)
