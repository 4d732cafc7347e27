# vision: the seed's vision sensor (V.B a, V.C.1): scattered blocks, a fixed
# top-down camera, and image processing that finds every block from pixels.
add_library(jenga_vision STATIC scatter.cpp segmentation.cpp silhouette.cpp block_detector.cpp evaluation.cpp)
target_include_directories(jenga_vision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jenga_vision PUBLIC jenga_render jenga_imaging Eigen3::Eigen)
