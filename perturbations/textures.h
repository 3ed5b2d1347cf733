// The texture set of the texture factors. COLOSSEUM draws from 213 photographs that cannot be
// shipped here; these are made in code instead (OpenCV), deterministically from their index:
// value noise, stripes, checks, wood, marble, dots, bricks and plaid, each at several scales and in
// several palettes, so that the same index is the same image on every machine.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mjbench::perturbations {

inline constexpr int kTextureCount = 240;

// Texture `index` (0 <= index < kTextureCount) as `size` x `size` RGB bytes, row-major from the
// top row. Images are made once per process and size and then shared.
const std::vector<uint8_t>& TextureImage(int index, int size);
// "marble 3 (palette 1)": what a texture is, for records and docs.
std::string TextureName(int index);

}  // namespace mjbench::perturbations
