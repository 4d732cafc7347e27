# render: the GL-free scene description and camera, and the OSMesa renderer.
# Only this part (and nothing above engine/) includes GL headers.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(jenga_render STATIC
  camera.cpp
  scene_builder.cpp
  default_scene.cpp
  pick.cpp
  gl_util.cpp
  gl_meshes.cpp
  shaders.cpp
  render_targets.cpp
  post_aa.cpp
  renderer.cpp
  renderer_baseline.cpp)
target_include_directories(jenga_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga_render
  PUBLIC jenga_robots jenga_imaging Eigen3::Eigen
  PRIVATE jenga_robots_io PkgConfig::OSMESA nlohmann_json::nlohmann_json Threads::Threads)
