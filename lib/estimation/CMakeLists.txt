file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ridesense_estimation ${sources})
add_library(ridesense::estimation ALIAS ridesense_estimation)
target_compile_features(ridesense_estimation PUBLIC cxx_std_17)
target_link_libraries(ridesense_estimation PUBLIC ridesense::reduced)
# The tests' paper model is fitted from the multibody model (test/paper_model.h).
ridesense_add_tests_in(${CMAKE_CURRENT_SOURCE_DIR} LIBS ridesense::estimation ridesense::reduced_fit ridesense::io)
