# bench/export_bench: jenga export of a 30 s session at 1280x720, 30 fps, ratio
# to real time, beside plain ffmpeg (libx264) encoding the same raw frames from
# a pipe; with the stages (replay, render, encode) timed on their own
add_executable(export_bench ${CMAKE_CURRENT_LIST_DIR}/export_bench.cpp ${CMAKE_CURRENT_LIST_DIR}/machine.cpp)
target_include_directories(export_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(export_bench PRIVATE jenga_web jenga_video jenga_robots_io)
