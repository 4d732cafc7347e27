# game: rules, turns, skills, sessions. Where robots, planners and engine meet.
find_package(Git QUIET)
set(JENGA_BUILD_ID "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE JENGA_BUILD_ID
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()

add_library(jenga_game STATIC tower_rules.cpp session.cpp motion.cpp session_codec.cpp planning_scene.cpp
  skills/skill_planner.cpp skills/build.cpp skills/take.cpp skills/push.cpp skills/take_skill.cpp skills/place.cpp
  skills/camera_perception.cpp skills/tower_watch.cpp arm_motion.cpp turn.cpp game.cpp game_snapshot.cpp replay.cpp hints.cpp hint_worker.cpp)
target_include_directories(jenga_game PUBLIC ${PROJECT_SOURCE_DIR})
find_package(ZLIB REQUIRED)  # the session's motion chunks (game/motion.h)
target_link_libraries(jenga_game PUBLIC jenga_physics jenga_planners jenga_vision nlohmann_json::nlohmann_json
  PRIVATE ZLIB::ZLIB)
set_source_files_properties(session.cpp PROPERTIES COMPILE_DEFINITIONS "JENGA_BUILD_ID=\"${JENGA_BUILD_ID}\"")

# lab mode (game/lab/CMakeLists.txt)
add_subdirectory(lab)
