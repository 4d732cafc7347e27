// PNG encode/decode through libpng's simplified API (stills and tests).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/imaging/image.h"

namespace jenga {

// throw std::runtime_error with libpng's message
std::vector<uint8_t> encode_png(const Image& image);
Image decode_png(const std::vector<uint8_t>& bytes);  // any PNG, converted to RGB8

void write_png(const std::string& path, const Image& image);
Image read_png(const std::string& path);

// whole-file helpers used by the CLI for .png and .jpg outputs
void write_file(const std::string& path, const std::vector<uint8_t>& bytes);
std::vector<uint8_t> read_file(const std::string& path);

}  // namespace jenga
