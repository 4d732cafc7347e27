# bench/web_load_bench: the server under load on loopback (issue 7): N MJPEG
# viewers plus a steady REST rate while autoplay runs, beside the same run
# with no viewers; then viewer connect/disconnect cycles for thread and memory
# growth. On demand: build/bench/web_load_bench [--duration S] (default 60 s)
add_executable(web_load_bench ${CMAKE_CURRENT_LIST_DIR}/web_load_bench.cpp ${CMAKE_CURRENT_LIST_DIR}/machine.cpp)
target_include_directories(web_load_bench PRIVATE ${PROJECT_SOURCE_DIR})
# httplib and its compile switches come with jenga_web (jenga_httplib)
target_link_libraries(web_load_bench PRIVATE jenga_web jenga_robots_io)
