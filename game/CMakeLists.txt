# game: rules, turns, skills, sessions. Where robots, planners and engine meet.
add_library(jenga_game STATIC tower_rules.cpp)
target_include_directories(jenga_game PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga_game PUBLIC jenga_physics_defs)
