# issue 8: exporting sessions to video (web/session_export, web/export_jobs,
# app/cmd_export). The CLI and job tests run the jenga executable.
jenga_add_test(session_export_test session_export_test.cpp jenga_web jenga_robots_io)
jenga_add_test(cmd_export_test cmd_export_test.cpp jenga_web jenga_robots_io)
target_compile_definitions(cmd_export_test PRIVATE JENGA_BIN="$<TARGET_FILE:jenga>")
add_dependencies(cmd_export_test jenga)
jenga_add_test(export_jobs_test export_jobs_test.cpp jenga_web jenga_robots_io)
target_compile_definitions(export_jobs_test PRIVATE JENGA_BIN="$<TARGET_FILE:jenga>")
add_dependencies(export_jobs_test jenga)
# this test includes httplib.h: it must say the switches Debian's library was
# built with (they change httplib's class layouts), from pkg-config
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB_EXPORT_TEST REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(OpenSSL REQUIRED)
jenga_add_test(export_routes_test export_routes_test.cpp jenga_web jenga_robots_io
               PkgConfig::HTTPLIB_EXPORT_TEST OpenSSL::SSL OpenSSL::Crypto)
target_compile_definitions(export_routes_test PRIVATE JENGA_BIN="$<TARGET_FILE:jenga>")
add_dependencies(export_routes_test jenga)
# issue 19: the committed format-2 sessions, drawn from their recorded motion
# by every later build; a change of physics on purpose (replay and jenga replay)
jenga_add_test(fixture_motion_test fixture_motion_test.cpp jenga_web jenga_robots_io)
target_compile_definitions(fixture_motion_test PRIVATE JENGA_BIN="$<TARGET_FILE:jenga>"
                           JENGA_V2_FIXTURES_DIR="${PROJECT_SOURCE_DIR}/tests/fixtures/sessions/v2")
add_dependencies(fixture_motion_test jenga)
