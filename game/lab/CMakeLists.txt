# lab mode's computations below the web layer (issue 9): typed results, no JSON, no HTTP
add_library(jenga_game_lab STATIC ik_report.cpp)
target_include_directories(jenga_game_lab PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga_game_lab PUBLIC jenga_planners jenga_robots)
