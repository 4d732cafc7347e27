# bench/ik_bench: closed form, the seed's Newton-Raphson and KDL's solvers on the same poses
find_package(orocos_kdl REQUIRED)
add_executable(ik_bench ${CMAKE_CURRENT_LIST_DIR}/ik_bench.cpp ${CMAKE_CURRENT_LIST_DIR}/machine.cpp)
target_include_directories(ik_bench PRIVATE ${PROJECT_SOURCE_DIR} ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(ik_bench PRIVATE jenga_robots jenga_robots_io benchmark::benchmark ${orocos_kdl_LIBRARIES})
