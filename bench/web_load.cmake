# bench/web_load_bench: the server under load on loopback (issues 7 and 18):
# rooms with viewers of their own cameras beside one room, 16 tabs beside no
# viewers, half-open connections from one address, and room and viewer
# create/close cycles for thread, memory and descriptor growth. On demand:
# build/bench/web_load_bench [--duration S] (default 40 s a load run, ~7 min in all)
add_executable(web_load_bench
  ${CMAKE_CURRENT_LIST_DIR}/web_load_bench.cpp
  ${CMAKE_CURRENT_LIST_DIR}/web_load_clients.cpp
  ${CMAKE_CURRENT_LIST_DIR}/web_load_limits.cpp
  ${CMAKE_CURRENT_LIST_DIR}/machine.cpp)
target_include_directories(web_load_bench PRIVATE ${PROJECT_SOURCE_DIR})
# httplib and its compile switches come with jenga_web (jenga_httplib)
target_link_libraries(web_load_bench PRIVATE jenga_web jenga_robots_io)
