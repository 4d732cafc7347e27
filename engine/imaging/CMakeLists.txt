# imaging: the Image type, JPEG (libjpeg-turbo's TurboJPEG API) and PNG (libpng).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
add_library(jenga_imaging STATIC image.cpp jpeg.cpp png_codec.cpp)
target_include_directories(jenga_imaging PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga_imaging PRIVATE PkgConfig::TURBOJPEG PkgConfig::LIBPNG)
