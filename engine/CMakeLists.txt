# engine: physics (ODE), render (OSMesa), imaging (JPEG/PNG), vision.
# Only engine/ includes ODE or GL headers. Each part is its own library;
# jenga_engine gathers the parts that exist.
add_library(jenga_engine INTERFACE)
foreach(part physics imaging render vision video)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt")
    add_subdirectory(${part})
    target_link_libraries(jenga_engine INTERFACE jenga_${part})
  endif()
endforeach()
