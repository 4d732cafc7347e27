# web: HTTP (cpp-httplib, Debian's compiled 0.11.4), REST, MJPEG, events, static UI.
# Only web/ includes httplib.
# Debian's library is compiled with OpenSSL, zlib and brotli support, and
# those switches change the layout of httplib's classes (Client and Request
# gain members): every file that includes httplib.h must say them too, or it
# corrupts memory (seen in a bench). pkg-config gives exactly the library's
# switches; jenga_web passes them on to whatever links it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(OpenSSL REQUIRED)
add_library(jenga_httplib INTERFACE)
target_link_libraries(jenga_httplib INTERFACE PkgConfig::HTTPLIB OpenSSL::SSL OpenSSL::Crypto)
find_package(Threads REQUIRED)
# every .cpp here is part of the library (several routes files register
# themselves through server.cpp's Router)
file(GLOB JENGA_WEB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(jenga_web STATIC ${JENGA_WEB_SOURCES})
target_include_directories(jenga_web PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga_web PUBLIC jenga_game jenga_game_lab jenga_engine jenga_httplib Threads::Threads)
set_source_files_properties(server.cpp PROPERTIES COMPILE_DEFINITIONS JENGA_UI_DIR="${CMAKE_CURRENT_SOURCE_DIR}/ui")
