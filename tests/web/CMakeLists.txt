# httplib's compile switches (which change its class layouts) come with
# jenga_web (web/CMakeLists.txt: jenga_httplib)
jenga_add_test(server_test server_test.cpp jenga_web jenga_robots_io)
jenga_add_test(openapi_test openapi_test.cpp jenga_web jenga_robots_io)
jenga_add_test(fuzz_test fuzz_test.cpp jenga_web jenga_robots_io)
jenga_add_test(lab_test lab_test.cpp jenga_web jenga_robots_io)
jenga_add_test(api_test api_test.cpp jenga_web jenga_robots_io)
jenga_add_test(game_routes_test game_routes_test.cpp jenga_web jenga_robots_io)
jenga_add_test(hub_test hub_test.cpp jenga_web)
jenga_add_test(render_wait_test render_wait_test.cpp jenga_web jenga_robots_io)
# runs the jenga executable and stops it with SIGTERM / SIGINT
jenga_add_test(serve_signal_test serve_signal_test.cpp jenga_web jenga_robots_io)
target_compile_definitions(serve_signal_test PRIVATE JENGA_BIN="$<TARGET_FILE:jenga>")
add_dependencies(serve_signal_test jenga)
