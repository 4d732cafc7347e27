# web: HTTP (cpp-httplib, Debian's compiled 0.11.4), REST, MJPEG, events, static UI.
# Only web/ includes httplib.
find_library(HTTPLIB_LIBRARY NAMES cpp-httplib REQUIRED)
find_package(Threads REQUIRED)
# every .cpp here is part of the library (several routes files register
# themselves through server.cpp's Router)
file(GLOB JENGA_WEB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(jenga_web STATIC ${JENGA_WEB_SOURCES})
target_include_directories(jenga_web PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga_web PUBLIC jenga_game jenga_engine Threads::Threads PRIVATE ${HTTPLIB_LIBRARY})
target_compile_definitions(jenga_web PRIVATE JENGA_UI_DIR="${CMAKE_CURRENT_SOURCE_DIR}/ui")
