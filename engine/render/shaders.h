// GLSL sources of the renderer's passes. Private to engine/render.
#pragma once

namespace jenga::gl::shaders {

extern const char* const kLitVertex;     // instanced shapes, world position, shadow coordinate
extern const char* const kLitFragment;   // Blinn-Phong, PCF shadow, procedural wood, highlight, tone map
extern const char* const kDepthVertex;   // shadow map
extern const char* const kDepthFragment;
extern const char* const kIdVertex;      // flat pick-id colours
extern const char* const kIdFragment;
extern const char* const kBackgroundVertex;  // full-screen gradient
extern const char* const kBackgroundFragment;

constexpr int kMaxLights = 4;

}  // namespace jenga::gl::shaders
