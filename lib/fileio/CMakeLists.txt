# File machinery, below every file format: crash-safe HDF5 writing and checked reading (RAII over
# the HDF5 C API), the checked YAML reader and its ConfigError, crash-safe text files. Knows no
# file format of the toolchain (those are in lib/io).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ridesense_fileio ${sources})
add_library(ridesense::fileio ALIAS ridesense_fileio)
target_compile_features(ridesense_fileio PUBLIC cxx_std_17)
# yaml_reader.h includes <yaml-cpp/yaml.h>; no header includes <hdf5.h> but hdf5_detail.h, which
# only this library's sources use.
# zlib: the chunks of tables are deflated here for direct chunk writes (hdf5_chunk_codec.h), by
# the zlib HDF5 itself uses.
find_package(ZLIB REQUIRED)
target_link_libraries(ridesense_fileio PUBLIC ridesense::math yaml-cpp PRIVATE HDF5::HDF5 ZLIB::ZLIB)
ridesense_add_tests_in(${CMAKE_CURRENT_SOURCE_DIR} LIBS ridesense::fileio HDF5::HDF5)
