# planners: collision model, validity and motion checks, RRT-Connect,
# shortcutting, time parameterization, Cartesian lines, two-arm timing.
# Eigen and robots/ only (DESIGN.md "Layers"): nothing else may be linked here.
add_library(jenga_planners STATIC
  arm_spheres.cpp
  collision_world.cpp
  arm_checker.cpp
  arm_checker_avx2.cpp
  motion_validator.cpp
  nearest_neighbors.cpp
  rrt_connect.cpp
  shortcut.cpp
  trajectory.cpp
  cartesian.cpp
  two_arm.cpp
  planner.cpp)
# the SIMD path must round exactly as the scalar one: no contraction into
# fused multiply-adds (its functions target avx2 alone, never -march)
set_source_files_properties(arm_checker_avx2.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(jenga_planners PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga_planners PUBLIC jenga_robots Eigen3::Eigen)

# enforce the layer: fail the configure if anything else was linked
get_target_property(_planners_links jenga_planners LINK_LIBRARIES)
foreach(_lib ${_planners_links})
  if(NOT _lib MATCHES "^(jenga_robots|Eigen3::Eigen)$")
    message(FATAL_ERROR "jenga_planners may link only jenga_robots and Eigen, not ${_lib}")
  endif()
endforeach()
