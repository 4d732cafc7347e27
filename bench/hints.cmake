# bench/hints_bench: the look-ahead hints under load (issue 20): one tab on a
# default one-player room, hints off (the anchor) then on, side by side: the
# time until every legal block's hint is in after a turn, the simulation's
# real-time factor and the picture's frame rate meanwhile. On demand:
# build/bench/hints_bench [--seed S] [--window S] (about 3 minutes)
add_executable(hints_bench
  ${CMAKE_CURRENT_LIST_DIR}/hints_bench.cpp
  ${CMAKE_CURRENT_LIST_DIR}/web_load_clients.cpp
  ${CMAKE_CURRENT_LIST_DIR}/machine.cpp)
target_include_directories(hints_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hints_bench PRIVATE jenga_web jenga_robots_io)
