cmake_minimum_required(VERSION 3.25)
project(jenga VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# warnings on everywhere, and the build stays clean of them
add_compile_options(-Wall -Wextra -Wpedantic)

option(JENGA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(JENGA_BUILD_BENCH "Build the benchmarks (run on demand)" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)

# where the data lives; the binary also looks next to itself and in $JENGA_ASSETS
# (defined for the one file that reads it, so that the other files' compile
# lines do not depend on where the checkout lies)
set(JENGA_ASSETS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/assets")

# layers: dependencies point down only (see README)
add_subdirectory(robots)
foreach(layer planners engine game web)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt")
    add_subdirectory(${layer})
  endif()
endforeach()
add_subdirectory(app)

if(JENGA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(JENGA_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# ThreadSanitizer builds (scripts/sanitize.sh tsan): GCC instruments the ifunc
# resolvers of target_clones functions with __tsan_func_entry, and the loader
# runs those resolvers while relocating the executable, before libtsan is
# initialised (the binary crashes before main). Those files are built without
# the function entry/exit hooks (their memory accesses are still checked;
# only their frames are missing from the reports' stacks).
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=thread")
  file(GLOB_RECURSE _jenga_sources CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/robots/*.cpp ${PROJECT_SOURCE_DIR}/planners/*.cpp
       ${PROJECT_SOURCE_DIR}/engine/*.cpp ${PROJECT_SOURCE_DIR}/game/*.cpp
       ${PROJECT_SOURCE_DIR}/web/*.cpp ${PROJECT_SOURCE_DIR}/app/*.cpp)
  foreach(_source ${_jenga_sources})
    file(STRINGS ${_source} _clones REGEX "target_clones")
    if(_clones)
      get_filename_component(_dir ${_source} DIRECTORY)
      set_property(SOURCE ${_source} DIRECTORY ${_dir} APPEND PROPERTY
                   COMPILE_OPTIONS --param=tsan-instrument-func-entry-exit=0)
    endif()
  endforeach()
endif()
