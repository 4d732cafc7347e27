# bench/physics_bench: real-time factor of the World on one core, beside stock
# ODE settings (dt 1 ms, 50 iterations, no sleeping) on the same scene
add_executable(physics_bench ${CMAKE_CURRENT_LIST_DIR}/physics_bench.cpp ${CMAKE_CURRENT_LIST_DIR}/machine.cpp)
target_include_directories(physics_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(physics_bench PRIVATE jenga_physics jenga_robots benchmark::benchmark)
