#include "engine/render/shaders.h"

namespace jenga::gl::shaders {

// shared instance attribute block (see gl_meshes.h Instance)
#define JENGA_INSTANCE_ATTRIBUTES                   \
  "layout(location = 0) in vec3 a_pos;\n"           \
  "layout(location = 1) in vec3 a_nrm;\n"           \
  "layout(location = 2) in vec4 i_m0;\n"            \
  "layout(location = 3) in vec4 i_m1;\n"            \
  "layout(location = 4) in vec4 i_m2;\n"            \
  "layout(location = 5) in vec4 i_m3;\n"            \
  "layout(location = 6) in vec4 i_scale;\n"         \
  "layout(location = 7) in vec4 i_color;\n"         \
  "layout(location = 8) in vec4 i_mat;\n"           \
  "layout(location = 9) in vec4 i_id;\n"

// compiled with the same prefix as the fragment shader (after #version)
const char* const kLitVertex = JENGA_INSTANCE_ATTRIBUTES R"(
uniform mat4 u_viewproj;
uniform mat4 u_shadow_matrix;  // world -> shadow map texture coordinates and depth
uniform float u_normal_offset; // m: look the shadow up this far out along the normal
uniform vec3 u_light_dir[4];   // towards the light, unit
uniform vec3 u_light_color[4]; // linear, times intensity
uniform vec3 u_ambient_sky;
uniform vec3 u_ambient_ground;
out vec3 v_pos_W;
out vec3 v_fill;  // light from the sky and the lights after the key: per vertex, exact on flat faces
out vec3 v_nrm_W;
out vec3 v_local;
out vec3 v_shadow;
flat out vec3 v_size;
flat out vec4 v_color;
flat out vec4 v_mat;
flat out float v_highlight;
void main() {
  mat4 M = mat4(i_m0, i_m1, i_m2, i_m3);
  vec3 local = a_pos * i_scale.xyz;
  vec4 p_W = M * vec4(local, 1.0);
  v_pos_W = p_W.xyz;
  // inverse-transpose of rotation * scale is rotation * scale^-1
  v_nrm_W = mat3(M) * (a_nrm / i_scale.xyz);
  vec3 n = normalize(v_nrm_W);
  v_fill = mix(u_ambient_ground, u_ambient_sky, 0.5 + 0.5 * n.z);
  for (int k = 1; k < NUM_LIGHTS; ++k) v_fill += u_light_color[k] * max(dot(n, u_light_dir[k]), 0.0);
  v_local = local;
  v_size = i_scale.xyz;
  // normal-offset shadows: looking the map up a texel or two off the surface
  // keeps acne away without a depth bias that would detach contact shadows
  v_shadow = (u_shadow_matrix * vec4(p_W.xyz + u_normal_offset * normalize(mat3(M) * (a_nrm / i_scale.xyz)), 1.0)).xyz;
  v_color = i_color;
  v_mat = i_mat;
  v_highlight = i_scale.w;
  gl_Position = u_viewproj * p_W;
}
)";

// compiled once per variant: the prefix defines WOOD, SHADOWS, UNLIT (0/1)
// and NUM_LIGHTS, so that llvmpipe, which runs both sides of a branch on its
// SIMD lanes, never pays for noise or shadow taps a shape does not use
const char* const kLitFragment = R"(
in vec3 v_pos_W;
in vec3 v_fill;
in vec3 v_nrm_W;
in vec3 v_local;
in vec3 v_shadow;
flat in vec3 v_size;
flat in vec4 v_color;
flat in vec4 v_mat;
flat in float v_highlight;
uniform vec3 u_eye_W;
uniform vec3 u_light_dir[4];   // towards the light, unit
uniform vec3 u_light_color[4]; // linear, times intensity
uniform sampler2DShadow u_shadow_map;
uniform float u_shadow_radius;  // PCF kernel radius in shadow-map texture units
uniform float u_shadow_floor_z; // m: below the shadow bounds (under the table top) the key light is blocked
uniform vec3 u_highlight;       // linear colour of the highlight tint
out vec4 frag;

// filmic tone curve (Narkowicz's ACES fit), then display gamma 2.0: sqrt
// costs a fraction of pow on llvmpipe and differs from sRGB by a few levels
vec3 tone_map(vec3 x) {
  x = clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
  return sqrt(x);
}

// t^s for the Blinn-Phong lobe without pow: llvmpipe evaluates pow as
// exp2(s * log2(t)), two long polynomials a pixel. Near t = 1, t^s =
// exp(s ln t) ~ exp(-s (1 - t)) ~ (1 - s (1 - t) / 8)^8: three squarings,
// the same peak and width, a lobe that ends where t^s is under 1 %
float spec_power(float t, float s) {
  float x = max(1.0 - s * (1.0 - t) * 0.125, 0.0);
  x *= x;
  x *= x;
  return x * x;
}

#if WOOD
// integer hash to [0, 1) (Jarzynski & Olano, "Hash Functions for GPU Rendering", 2020: PCG)
uint pcg(uint v) {
  uint state = v * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}
// one PCG round per lattice point: the primes decorrelate the axes (Teschner et al. 2003)
float hash3(ivec3 p) {
  return float(pcg(uint(p.x) * 73856093u ^ uint(p.y) * 19349663u ^ uint(p.z) * 83492791u)) * (1.0 / 4294967296.0);
}

// trilinear value noise in [0, 1)
float vnoise(vec3 p) {
  ivec3 i = ivec3(floor(p));
  vec3 f = fract(p);
  f = f * f * (3.0 - 2.0 * f);
  float a = mix(hash3(i), hash3(i + ivec3(1, 0, 0)), f.x);
  float b = mix(hash3(i + ivec3(0, 1, 0)), hash3(i + ivec3(1, 1, 0)), f.x);
  float c = mix(hash3(i + ivec3(0, 0, 1)), hash3(i + ivec3(1, 0, 1)), f.x);
  float d = mix(hash3(i + ivec3(0, 1, 1)), hash3(i + ivec3(1, 1, 1)), f.x);
  return mix(mix(a, b, f.y), mix(c, d, f.y), f.z);
}

// Procedural wood of a block (local metres, x along the length). The grain
// runs along the block: the tree's axis is parallel to x, some centimetres
// off the block, so long faces show stretched growth rings (flat-sawn
// figure) and the end faces show ring arcs. The seed moves the axis, the ring
// spacing and the tint so that no two blocks look alike.
vec3 wood(vec3 p, float seed, vec3 base) {
  uint s = uint(seed);
  float h1 = float(pcg(s * 3u + 1u)) / 4294967296.0;
  float h2 = float(pcg(s * 3u + 2u)) / 4294967296.0;
  float h3 = float(pcg(s * 3u + 3u)) / 4294967296.0;
  vec2 axis = vec2(mix(-0.05, 0.05, h1), mix(0.03, 0.09, h2) * (h3 < 0.5 ? -1.0 : 1.0));
  float spacing = mix(0.0022, 0.0036, h3);  // m between growth rings
  // the rings wander slowly along the length and around the tree
  float wobble = vnoise(vec3(p.x * 18.0 + seed, p.y * 60.0, p.z * 60.0)) - 0.5;
  float r = length(p.yz - axis) + 0.0016 * wobble;
  float ring = fract(r / spacing);
  float late = smoothstep(0.62, 0.9, ring) * (1.0 - smoothstep(0.93, 1.0, ring));
  // fine fibres: streaks along x
  float fibre = vnoise(vec3(p.x * 35.0, p.y * 2200.0, p.z * 2200.0));
  vec3 tint = vec3(1.0 + 0.10 * (h1 - 0.5), 1.0 + 0.08 * (h2 - 0.5), 1.0 + 0.12 * (h3 - 0.5)) * mix(0.82, 1.08, h2);
  vec3 late_color = base * vec3(0.70, 0.60, 0.50);
  return tint * mix(base, late_color, late * 0.8) * (0.93 + 0.1 * fibre);
}
#endif

#if SHADOWS
// PCF_TAPS (1, 2 or 4) taps on a rotated grid, each a bilinear 2x2 hardware
// compare: up to 16 weighted depth tests, a penumbra about 2 kernel radii wide
#if PCF_TAPS == 4
const vec2 kTaps[4] = vec2[](vec2(-0.38, -0.92), vec2(0.92, -0.38), vec2(0.38, 0.92), vec2(-0.92, 0.38));
#elif PCF_TAPS == 2
const vec2 kTaps[2] = vec2[](vec2(-0.71, -0.71), vec2(0.71, 0.71));
#else
const vec2 kTaps[1] = vec2[](vec2(0.0, 0.0));
#endif

float shadow_factor(vec3 n, vec3 l) {
  // slope-scaled bias against acne on surfaces grazing the light
  float cos_t = clamp(dot(n, l), 0.05, 1.0);
  float bias = 0.0002 + 0.0004 * sqrt(1.0 - cos_t * cos_t) / cos_t;
  vec3 sc = v_shadow;
  float sum = 0.0;
  for (int k = 0; k < PCF_TAPS; ++k)
    sum += texture(u_shadow_map, vec3(sc.xy + kTaps[k] * u_shadow_radius, sc.z - bias));
  return sum * (1.0 / float(PCF_TAPS));
}
#endif

void main() {
#if UNLIT
  frag = vec4(tone_map(v_color.rgb * 1.2), v_color.a);  // overlays: the colour as given
#else
  vec3 n = normalize(v_nrm_W);
  if (!gl_FrontFacing) n = -n;
  vec3 v = normalize(u_eye_W - v_pos_W);
  vec3 albedo = v_color.rgb;
#if WOOD
  albedo = wood(v_local, v_mat.w, v_color.rgb);
  // worn, slightly rounded block edges catch less light: a dark seam
  // that lets every block of the tower read on its own
  vec3 to_edge = 0.5 * v_size - abs(v_local);
  vec3 a = abs(n);
  float e = a.x > a.y && a.x > a.z ? min(to_edge.y, to_edge.z)
          : (a.y > a.z ? min(to_edge.x, to_edge.z) : min(to_edge.x, to_edge.y));
  albedo *= mix(0.55, 1.0, smoothstep(0.0, 0.0011, e));
#endif
  // sky, fill and rim came per vertex; the key light per pixel: diffuse, a
  // Blinn-Phong highlight (energy-normalised, kept modest) and the shadow
  vec3 color = albedo * v_fill;
  {
    vec3 l = u_light_dir[0];
    float ndl = max(dot(n, l), 0.0);
    float spec = v_mat.x * (v_mat.y + 8.0) / 64.0 * spec_power(dot(n, normalize(l + v)), v_mat.y);
    float vis = 1.0;
#if SHADOWS
    vis = v_pos_W.z < u_shadow_floor_z ? 0.0 : shadow_factor(n, l);
#endif
    color += vis * u_light_color[0] * ((albedo + spec) * ndl);
  }
  color = mix(color, mix(color, u_highlight * 1.4, 0.35) + 0.25 * u_highlight, v_highlight);
  frag = vec4(tone_map(color), v_color.a);
#endif
}
)";

const char* const kDepthVertex = "#version 330 core\n" JENGA_INSTANCE_ATTRIBUTES R"(
uniform mat4 u_viewproj;
void main() {
  mat4 M = mat4(i_m0, i_m1, i_m2, i_m3);
  gl_Position = u_viewproj * (M * vec4(a_pos * i_scale.xyz, 1.0));
}
)";

const char* const kDepthFragment = R"(#version 330 core
void main() {}
)";

const char* const kIdVertex = "#version 330 core\n" JENGA_INSTANCE_ATTRIBUTES R"(
uniform mat4 u_viewproj;
flat out vec4 v_id;
void main() {
  mat4 M = mat4(i_m0, i_m1, i_m2, i_m3);
  v_id = i_id;
  gl_Position = u_viewproj * (M * vec4(a_pos * i_scale.xyz, 1.0));
}
)";

const char* const kIdFragment = R"(#version 330 core
flat in vec4 v_id;
out vec4 frag;
void main() { frag = v_id; }
)";

const char* const kBackgroundVertex = R"(#version 330 core
// one triangle that covers the screen, at the far plane
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0 - 1.0;
  gl_Position = vec4(p, 1.0, 1.0);
}
)";

const char* const kBackgroundFragment = R"(#version 330 core
uniform vec3 u_top;     // sRGB
uniform vec3 u_bottom;  // sRGB
uniform float u_height; // pixels
out vec4 frag;
void main() {
  // gl_FragCoord.y counts from the bottom; t = 0 at the top row edge
  float t = 1.0 - gl_FragCoord.y / u_height;
  frag = vec4(mix(u_top, u_bottom, t), 1.0);
}
)";

#undef JENGA_INSTANCE_ATTRIBUTES

}  // namespace jenga::gl::shaders
