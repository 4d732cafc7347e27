# bench/planning_bench: our RRT-Connect against OMPL's RRTConnect on the game's
# fixed problems, same validity checker, same motion validator. OMPL is used
# here only, never in planners/.
find_package(ompl REQUIRED)
add_executable(planning_bench ${CMAKE_CURRENT_LIST_DIR}/planning_bench.cpp)
target_include_directories(planning_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(planning_bench SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
# OMPL_LIBRARIES names the unversioned boost .so files of the -dev packages,
# absent here; libompl.so itself records its versioned boost dependencies
find_library(JENGA_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIRS} REQUIRED)
target_link_libraries(planning_bench PRIVATE jenga_planners jenga_robots_io benchmark::benchmark ${JENGA_OMPL_LIBRARY})
