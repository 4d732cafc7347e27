find_package(GTest REQUIRED)
include(GoogleTest)

# jenga_add_test(NAME SOURCE LIBS...): one gtest executable per source file
function(jenga_add_test name source)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

file(GLOB test_dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_dirs})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# the browser tests: node's test runner, Debian's Chromium, playwright-core (scripts/test.sh installs it)
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE AND EXISTS /usr/bin/chromium AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/node_modules/playwright-core)
  # one ctest per tests/e2e/<name>.test.mjs: e2e_<name>
  file(GLOB JENGA_E2E_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*.test.mjs)
  foreach(e2e_file ${JENGA_E2E_TESTS})
    get_filename_component(e2e_name ${e2e_file} NAME)
    string(REPLACE ".test.mjs" "" e2e_name ${e2e_name})
    add_test(NAME e2e_${e2e_name} COMMAND ${NODE_EXECUTABLE} --test ${e2e_file}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/e2e)
    set_tests_properties(e2e_${e2e_name} PROPERTIES ENVIRONMENT "JENGA_BIN=$<TARGET_FILE:jenga>" TIMEOUT 600 LABELS e2e)
  endforeach()
endif()

# the cluster behind nginx (scripts/cluster.sh): node's test runner and plain
# fetch, no browser; it skips itself when there is no nginx and it may not install one
if(NODE_EXECUTABLE)
  add_test(NAME cluster COMMAND ${NODE_EXECUTABLE} --test --test-reporter=tap ${CMAKE_CURRENT_SOURCE_DIR}/cluster/cluster.test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(cluster PROPERTIES ENVIRONMENT "JENGA_BIN=$<TARGET_FILE:jenga>" TIMEOUT 600 LABELS cluster
                       SKIP_REGULAR_EXPRESSION "# SKIP")
endif()
