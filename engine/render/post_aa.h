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
// `scratch` keeps memory between frames; `before`, when given (as many
// bytes), gets the pixels as they were (copied on the pass's threads)
void post_aa(uint8_t* rgba, int width, int height, std::vector<uint8_t>& scratch, const PostAaOptions& options = {},
             uint8_t* before = nullptr);

// how far a pixel's result reaches: it reads the pixels up to this many rows
// or columns away (the edge walk, then one across it)
inline int post_aa_reach(const PostAaOptions& options = {}) { return options.max_search + 1; }

// The pixels of post_aa(copy of `raw`) inside the rectangle [x0, x1) x
// [y0, y1) and up to post_aa_reach() around it, written into `out` (both
// width * height * 4 bytes, the same row order); the rest of `out` is left as
// it is. Exactly what the whole-image pass gives those pixels: it runs on a
// piece of `raw` two reaches wider, whose cut edges are too far to matter.
// `piece` and `scratch` keep memory between calls.
void post_aa_region(const uint8_t* raw, uint8_t* out, int width, int height, int x0, int y0, int x1, int y1,
                    std::vector<uint8_t>& piece, std::vector<uint8_t>& scratch, const PostAaOptions& options = {});

}  // namespace jenga
