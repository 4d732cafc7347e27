find_library(HTTPLIB_LIBRARY_TEST NAMES cpp-httplib REQUIRED)
# Debian's libcpp-httplib is built with CPPHTTPLIB_OPENSSL_SUPPORT, which adds
# members to Client and Request: a file that includes httplib.h without it
# makes a Client smaller than the library writes into (stack corruption seen
# in bench/web_load_bench). So every file here says it too.
find_package(OpenSSL REQUIRED)
add_compile_definitions(CPPHTTPLIB_OPENSSL_SUPPORT)
link_libraries(OpenSSL::SSL OpenSSL::Crypto)
jenga_add_test(server_test server_test.cpp jenga_web jenga_robots_io ${HTTPLIB_LIBRARY_TEST})
jenga_add_test(openapi_test openapi_test.cpp jenga_web jenga_robots_io ${HTTPLIB_LIBRARY_TEST})
jenga_add_test(fuzz_test fuzz_test.cpp jenga_web jenga_robots_io ${HTTPLIB_LIBRARY_TEST})
jenga_add_test(lab_test lab_test.cpp jenga_web jenga_robots_io ${HTTPLIB_LIBRARY_TEST})
jenga_add_test(api_test api_test.cpp jenga_web jenga_robots_io ${HTTPLIB_LIBRARY_TEST})
