# The fit of the reduced model from the multibody model (fitmodel): the only part of the reduced
# model that needs the 14-dof model, apart so that the filter (ridesense::estimation) does not
# link it.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ridesense_reduced_fit ${sources})
add_library(ridesense::reduced_fit ALIAS ridesense_reduced_fit)
target_compile_features(ridesense_reduced_fit PUBLIC cxx_std_17)
target_link_libraries(ridesense_reduced_fit PUBLIC ridesense::reduced ridesense::multibody)
# Tests load the shipped configs/vehicle.yaml through the io layer.
ridesense_add_tests_in(${CMAKE_CURRENT_SOURCE_DIR} LIBS ridesense::reduced_fit ridesense::io)
