// RGB -> Y'CbCr 4:2:0, BT.709, limited range (16..235 luma, 16..240 chroma):
// what H.264 in MP4 carries and what the writer's stream tags say. One pass
// over each pair of rows in fixed point, reading the renderer's RGBA rows
// bottom-up or an Image's RGB rows top-down as they are; chroma is the
// average of each 2x2 block (the MPEG-2 / H.264 default siting is ignored,
// as swscale's unscaled conversion does). Measured at 1280x720 on this
// machine (loaded): 1.2-2.2 ms a frame against 1.8-3.4 ms for libswscale's
// bicubic path, and the writer converts straight from the renderer's
// read-back instead of copying it into a queue first. RGBA (the renderer's
// read-back) takes a vectorised path with the same results: 0.5 ms a frame
// against 1.3 ms for the one-pass loop (same process, loaded machine).
#pragma once

#include <cstdint>

namespace jenga {

struct YuvPlanes {
  uint8_t* y = nullptr;
  uint8_t* u = nullptr;  // Cb
  uint8_t* v = nullptr;  // Cr
  int y_stride = 0, u_stride = 0, v_stride = 0;  // bytes a row
};

// `pixels`: width * height pixels of `channels` (3: RGB, 4: RGBX, the 4th
// byte ignored) bytes, rows packed; bottom_up says row 0 is the picture's
// bottom row. width and height are even (the caller checks).
void rgb_to_yuv420(const uint8_t* pixels, int width, int height, int channels, bool bottom_up,
                   const YuvPlanes& out);

}  // namespace jenga
