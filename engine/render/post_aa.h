// Anti-aliasing after the fact, on the CPU: an FXAA-style pass (after
// Lottes, "FXAA", NVIDIA 2009) over the read-back RGBA pixels. On llvmpipe a
// 4x MSAA target costs more than the whole shaded frame, and a full-screen
// FXAA shader pays for its texture fetches on every pixel; here only the few
// per cent of pixels on a contrast edge do any work.
#pragma once

#include <cstdint>
#include <vector>

namespace jenga {

struct PostAaOptions {
  // an edge needs a local luma range above max(absolute, relative * local max)
  int threshold_absolute = 12;       // of 255: below this, dark noise is left alone
  float threshold_relative = 0.125f; // FXAA's "high quality" edge threshold
  int max_search = 8;                // pixels walked along an edge each way
};

// anti-aliases `rgba` (width * height * 4 bytes, any row order) in place;
// `scratch` keeps memory between frames
void post_aa(uint8_t* rgba, int width, int height, std::vector<uint8_t>& scratch, const PostAaOptions& options = {});

}  // namespace jenga
