file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ridesense_multibody ${sources})
add_library(ridesense::multibody ALIAS ridesense_multibody)
target_compile_features(ridesense_multibody PUBLIC cxx_std_17)
target_link_libraries(ridesense_multibody
  PUBLIC ridesense::vehicle
  PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
          SUNDIALS::sunnonlinsolfixedpoint)
# Tests load the shipped configs/vehicle.yaml through the io layer.
ridesense_add_tests_in(${CMAKE_CURRENT_SOURCE_DIR} LIBS ridesense::multibody ridesense::io)
