file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ridesense_reduced ${sources})
add_library(ridesense::reduced ALIAS ridesense_reduced)
target_compile_features(ridesense_reduced PUBLIC cxx_std_17)
# The fit (fitmodel) evaluates the multibody model; the reduced model itself needs only vehicle.
target_link_libraries(ridesense_reduced PUBLIC ridesense::multibody)
ridesense_add_tests_in(${CMAKE_CURRENT_SOURCE_DIR} LIBS ridesense::reduced ridesense::io)
