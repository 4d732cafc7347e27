// The OSMesa renderer: draws a RenderScene offscreen at any size. One
// Renderer owns one OSMesa context (llvmpipe) and is used from one thread.
//
// The shaded pass (render, render_frame): per-pixel Blinn-Phong with a
// hemisphere ambient and three directional lights, a PCF-filtered shadow map
// from the key light, procedural wood, MSAA, translucent ghosts and unlit
// overlays. The id pass (render_ids) draws every opaque shape in the flat
// colour of its pick id, for hover and for tests. The baseline pass is plain
// fixed-function GL lighting, the anchor of the benchmark.
//
// Work a frame does not redo: opaque shapes go front to back (llvmpipe tests
// depth before it shades, so hidden pixels cost little) and the background
// fills only what is left; the shadow map is kept while no caster moves; a
// scene equal to the last one (camera, lights, every instance) returns the
// picture in hand (RenderTimings.reused); a scene seen by the same camera
// draws again only the rectangles its changed shapes reach
// (RenderOptions.partial_redraw).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/imaging/image.h"
#include "engine/render/render_scene.h"

namespace jenga {

// The defaults are the stream's (and the video export's): the cheapest that
// keep the look on llvmpipe. still() trades time for the best picture (MSAA,
// more PCF taps, a finer shadow map).
struct RenderOptions {
  int msaa_samples = 0;         // 0 or 1: no multisampling (llvmpipe's MSAA costs more than a frame)
  bool post_aa = true;          // CPU FXAA-style pass on the read-back (post_aa.h)
  bool shadows = true;
  // 1, 2 or 4 bilinear shadow-map taps a pixel. One tap is the hardware
  // compare's 2x2 bilinear PCF: on llvmpipe each tap costs about a tenth of
  // the frame, and two taps offset by the softness drew a doubled penumbra
  // edge, where one draws a single soft one
  int pcf_taps = 1;
  // texels a side over the shadow casters (arms, tower: about 1.6 mm a texel);
  // llvmpipe's depth pass costs in proportion to the texels the casters cover
  int shadow_map_size = 512;
  float shadow_softness = 1.5f; // PCF kernel radius in texels (2 and 4 taps): the penumbra width
  // a frame whose camera, lights and overlays are the last frame's draws
  // again only the pixels its changed shapes can reach (their shapes and
  // their shadows, then or now), at most two rectangles, and keeps the rest:
  // the same pixels as drawing it all (tests compare them). Without MSAA only
  bool partial_redraw = true;
  // canvases kept (render_frame): beyond it, the least recently drawn is dropped
  int max_canvases = 8;

  static RenderOptions still() {
    RenderOptions o;
    o.msaa_samples = 4;
    o.post_aa = false;
    o.pcf_taps = 4;
    o.shadow_map_size = 2048;
    o.shadow_softness = 2.5f;
    return o;
  }
};

// pixels owned by the renderer (render_frame: until its canvas is drawn on
// again; the others: until the next id or baseline pass): RGBA8 rows
// bottom-up, as GL reads them (the JPEG encoder takes them as they are)
struct FrameView {
  int width = 0;
  int height = 0;
  const uint8_t* rgba = nullptr;
};

// per-pixel pick ids, rows top-down; kPickNone where no pickable shape is seen
struct IdImage {
  int width = 0;
  int height = 0;
  std::vector<uint32_t> ids;
  uint32_t at(int x, int y) const { return ids[static_cast<size_t>(y) * width + x]; }
};

// where the last render_frame spent its wall time (ms)
struct RenderTimings {
  double submit_ms = 0;   // building instance lists and issuing GL calls
  double execute_ms = 0;  // llvmpipe rasterising, waited for by the read-back
  double post_aa_ms = 0;  // the CPU anti-aliasing pass
  bool reused = false;    // the scene was the last one: its picture handed back
  int regions = 0;        // rectangles drawn again (the whole frame is one)
  double redrawn = 1.0;   // the fraction of the frame's pixels drawn again
};

class Renderer {
 public:
  // creates the OSMesa context and the GL objects; throws std::runtime_error
  explicit Renderer(const RenderOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // the shaded picture, at scene.camera's size, drawn on a canvas: each
  // canvas keeps its last picture and what it showed, so a view drawn on a
  // canvas of its own (one per stream that looks its own way) redraws only
  // what changed since its last frame (partial_redraw) however many other
  // views the renderer draws in between. Any id will do; a new id makes a
  // canvas (beyond options.max_canvases the least recently drawn is
  // dropped), and a frame's pixels stay valid until its canvas is drawn on
  // again or dropped
  FrameView render_frame(const RenderScene& scene, uint64_t canvas = 0);
  void drop_canvas(uint64_t canvas);  // frees its buffers; unknown ids are ignored
  size_t canvases() const;
  Image render(const RenderScene& scene);  // the same as an RGB image, rows top-down
  IdImage render_ids(const RenderScene& scene);
  // fixed-function lighting, no shadows, no AA: the benchmark's anchor
  FrameView render_baseline_frame(const RenderScene& scene);
  Image render_baseline(const RenderScene& scene);

  const RenderOptions& options() const;
  const RenderTimings& last_timings() const;
  std::string gl_renderer() const;  // e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// RGBA bottom-up to an RGB Image top-down
Image to_image(const FrameView& frame);

}  // namespace jenga
