# physics: the ODE world. Only this folder includes ODE headers.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

# the scene and tower definitions, free of ODE: planners and the renderer may
# link this without the simulator
add_library(jenga_physics_defs STATIC scene_def.cpp)
target_include_directories(jenga_physics_defs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga_physics_defs PUBLIC jenga_robots jenga_robots_io PRIVATE nlohmann_json::nlohmann_json)

add_library(jenga_physics STATIC world.cpp sim_script.cpp arm_rig.cpp contacts.cpp suction.cpp world_state.cpp ray_pick.cpp)
target_include_directories(jenga_physics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga_physics PUBLIC jenga_physics_defs PRIVATE PkgConfig::ODE nlohmann_json::nlohmann_json)
