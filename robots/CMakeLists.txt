# robots: arm model, FK, Jacobians, IK. Eigen only.
add_library(jenga_robots STATIC lie.cpp arm_model.cpp kinematics.cpp ik_analytic.cpp ik_newton.cpp)
target_include_directories(jenga_robots PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga_robots PUBLIC Eigen3::Eigen)

# loading ur3.json (header-only JSON parser) kept apart so jenga_robots stays Eigen-only
add_library(jenga_robots_io STATIC model_io.cpp)
target_link_libraries(jenga_robots_io PUBLIC jenga_robots PRIVATE nlohmann_json::nlohmann_json)
set_source_files_properties(model_io.cpp PROPERTIES COMPILE_DEFINITIONS JENGA_ASSETS_DIR="${JENGA_ASSETS_DIR}")
