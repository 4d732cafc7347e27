find_library(HTTPLIB_LIBRARY_TEST NAMES cpp-httplib REQUIRED)
jenga_add_test(server_test server_test.cpp jenga_web jenga_robots_io ${HTTPLIB_LIBRARY_TEST})
jenga_add_test(lab_test lab_test.cpp jenga_web jenga_robots_io ${HTTPLIB_LIBRARY_TEST})
