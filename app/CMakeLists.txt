find_package(CLI11 REQUIRED)
# every app/cmd_*.cpp registers one subcommand; compiled into the executable
# directly so their static registrations are kept
file(GLOB JENGA_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(jenga main.cpp ${JENGA_COMMANDS})
target_include_directories(jenga PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga PRIVATE jenga_robots jenga_robots_io CLI11::CLI11 nlohmann_json::nlohmann_json)
foreach(lib jenga_planners jenga_engine jenga_game jenga_web)
  if(TARGET ${lib})
    target_link_libraries(jenga PRIVATE ${lib})
  endif()
endforeach()
set_target_properties(jenga PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
