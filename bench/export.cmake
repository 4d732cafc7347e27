# bench/export_bench: jenga export of a 30 s session (played and recorded by the
# bench from a seed) at 1280x720, 30 fps, from the recorded motion and by
# re-simulation side by side, ratios to real time, beside plain ffmpeg
# (libx264) encoding the same raw frames from a pipe; with the stages (motion,
# replay, render, encode) timed on their own
add_executable(export_bench ${CMAKE_CURRENT_LIST_DIR}/export_bench.cpp ${CMAKE_CURRENT_LIST_DIR}/machine.cpp)
target_include_directories(export_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(export_bench PRIVATE jenga_web jenga_video jenga_robots_io)
