// The source of ridesense_pch_lib (cmake/build_time.cmake), the target that makes the
// libraries' precompiled header: compiled with that header forced in first, it only has to exist.
