file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ridesense_reduced ${sources})
add_library(ridesense::reduced ALIAS ridesense_reduced)
target_compile_features(ridesense_reduced PUBLIC cxx_std_17)
# The reduced model and its open-loop simulation need only the vehicle parameters; the fit from
# the multibody model is ridesense::reduced_fit (lib/reduced_fit).
target_link_libraries(ridesense_reduced PUBLIC ridesense::vehicle)
# reduced_model_test checks the model against a fit of the multibody model and its simulation.
ridesense_add_tests_in(${CMAKE_CURRENT_SOURCE_DIR} LIBS ridesense::reduced ridesense::reduced_fit ridesense::io)
