# video: H.264 / MP4 through FFmpeg's libraries (Debian's libavcodec with
# libx264, libavformat, libswscale): the writer for exports and a reader that
# probes and decodes, for tests.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
add_library(jenga_video STATIC mp4_writer.cpp video_reader.cpp yuv.cpp)
target_include_directories(jenga_video PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga_video PUBLIC jenga_imaging PRIVATE PkgConfig::LIBAV Threads::Threads)
