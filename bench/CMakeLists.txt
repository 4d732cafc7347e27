# Benchmarks: built by default, run on demand (never by ctest).
find_package(benchmark REQUIRED)
# each bench_<name>.cmake describes one benchmark executable
file(GLOB bench_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${bench_files})
  include(${f})
endforeach()
