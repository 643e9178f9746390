file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT sources)
  return()  # layer not written yet
endif()
add_library(ridesense_evaluation ${sources})
add_library(ridesense::evaluation ALIAS ridesense_evaluation)
target_compile_features(ridesense_evaluation PUBLIC cxx_std_17)
target_link_libraries(ridesense_evaluation PUBLIC ridesense::math)
ridesense_add_tests_in(${CMAKE_CURRENT_SOURCE_DIR} LIBS ridesense::evaluation)
