# bench/render_bench: shaded render (shadows + MSAA) + JPEG of the default scene
# at 640x480 and 1280x720, beside the fixed-function baseline of the same scene
add_executable(render_bench ${CMAKE_CURRENT_LIST_DIR}/render_bench.cpp ${CMAKE_CURRENT_LIST_DIR}/machine.cpp)
target_include_directories(render_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(render_bench PRIVATE jenga_render jenga_imaging benchmark::benchmark)
