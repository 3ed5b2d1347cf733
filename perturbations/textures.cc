#include "perturbations/textures.h"

#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/random.h"

namespace mjbench::perturbations {
namespace {

enum Family { kNoise, kStripes, kChecks, kWood, kMarble, kDots, kBricks, kPlaid, kFamilyCount };
constexpr std::array<const char*, kFamilyCount> kFamilyNames = {"noise",  "stripes", "checks", "wood",
                                                                "marble", "dots",    "bricks", "plaid"};
constexpr int kScales = 5;  // index / kFamilyCount = scale + kScales * palette

struct Recipe {
  Family family;
  int scale;    // 0 (coarse) .. kScales - 1 (fine)
  int palette;  // which draw of colours
};

Recipe RecipeOf(int index) {
  const int variant = index / kFamilyCount;
  return {static_cast<Family>(index % kFamilyCount), variant % kScales, variant / kScales};
}

cv::Vec3f RandomColour(sim::Rng& rng) {
  return {static_cast<float>(rng.Uniform()), static_cast<float>(rng.Uniform()), static_cast<float>(rng.Uniform())};
}

// A colour near `base` (for wood and brick tones), each channel moved by up to `spread`.
cv::Vec3f Near(const cv::Vec3f& base, float spread, sim::Rng& rng) {
  cv::Vec3f c;
  for (int k = 0; k < 3; ++k) c[k] = std::clamp(base[k] + spread * static_cast<float>(rng.Uniform(-1, 1)), 0.f, 1.f);
  return c;
}

// Fractal value noise in [0, 1]: grids of random values, coarse to fine, upsampled bicubically
// and summed with halving weights.
cv::Mat1f Noise(int size, int cells, int octaves, sim::Rng& rng) {
  cv::Mat1f out(size, size, 0.f);
  float weight = 1.f, total = 0.f;
  for (int o = 0; o < octaves; ++o, cells *= 2, weight *= 0.5f) {
    cv::Mat1f grid(cells + 1, cells + 1);
    for (int y = 0; y <= cells; ++y) {
      for (int x = 0; x <= cells; ++x) grid(y, x) = static_cast<float>(rng.Uniform());
    }
    cv::Mat1f up;
    cv::resize(grid, up, cv::Size(size, size), 0, 0, cv::INTER_CUBIC);
    out += weight * up;
    total += weight;
  }
  out /= total;
  cv::normalize(out, out, 0.f, 1.f, cv::NORM_MINMAX);
  return out;
}

// Blends two colours by t in [0, 1] per pixel.
cv::Mat3f Blend(const cv::Mat1f& t, const cv::Vec3f& a, const cv::Vec3f& b) {
  cv::Mat3f out(t.size());
  for (int y = 0; y < t.rows; ++y) {
    for (int x = 0; x < t.cols; ++x) out(y, x) = a + t(y, x) * (b - a);
  }
  return out;
}

cv::Mat3f Make(const Recipe& r, int size, sim::Rng& rng) {
  const float s = static_cast<float>(size);
  const int fine = 1 << r.scale;  // 1 .. 16: how many features across the image
  cv::Mat1f t(size, size);
  switch (r.family) {
    case kNoise: {
      t = Noise(size, 2 * fine, 4, rng);
      const cv::Vec3f a = RandomColour(rng), b = RandomColour(rng);
      return Blend(t, a, b);
    }
    case kStripes: {
      const double angle = rng.Uniform(0, M_PI), period = s / (2.0 * fine + 1.0);
      const double duty = rng.Uniform(0.3, 0.7);
      for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
          const double u = (x * std::cos(angle) + y * std::sin(angle)) / period;
          t(y, x) = u - std::floor(u) < duty ? 0.f : 1.f;
        }
      }
      cv::GaussianBlur(t, t, cv::Size(3, 3), 0.8);
      return Blend(t, RandomColour(rng), RandomColour(rng));
    }
    case kChecks: {
      const int cells = 2 * fine;
      for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) t(y, x) = static_cast<float>(((x * cells / size) + (y * cells / size)) % 2);
      }
      return Blend(t, RandomColour(rng), RandomColour(rng));
    }
    case kWood: {
      const cv::Mat1f grain = Noise(size, 4, 3, rng);
      const double cx = rng.Uniform(-0.5, 1.5) * s, cy = rng.Uniform(-2.0, -0.5) * s;
      const double rings = 4.0 + 3.0 * fine;
      for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
          const double d = std::hypot(x - cx, y - cy) / s * rings + 1.5 * grain(y, x);
          t(y, x) = static_cast<float>(std::pow(d - std::floor(d), 2.0));
        }
      }
      const cv::Vec3f light = Near({0.78f, 0.60f, 0.40f}, 0.15f, rng), dark = Near({0.45f, 0.28f, 0.14f}, 0.12f, rng);
      return Blend(t, light, dark);
    }
    case kMarble: {
      const cv::Mat1f turbulence = Noise(size, 3, 5, rng);
      const double freq = (1.0 + fine) * 2.0 * M_PI / s, twist = rng.Uniform(4.0, 9.0);
      for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
          const double v = 0.5 + 0.5 * std::sin(freq * (x + 0.5 * y) + twist * turbulence(y, x));
          t(y, x) = static_cast<float>(std::pow(v, 6.0));
        }
      }
      return Blend(t, Near({0.9f, 0.9f, 0.88f}, 0.1f, rng), RandomColour(rng) * 0.6f);
    }
    case kDots: {
      cv::Mat3f img(size, size, RandomColour(rng));
      const cv::Scalar dot(RandomColour(rng));
      const double spacing = s / (fine + 1.0), radius = spacing * rng.Uniform(0.15, 0.4);
      for (int row = 0; row <= fine + 1; ++row) {
        for (int col = 0; col <= fine + 1; ++col) {
          const double shift = row % 2 ? spacing / 2 : 0.0;
          cv::circle(img, cv::Point2d(col * spacing + shift, row * spacing), std::max(1, static_cast<int>(radius)), dot,
                     cv::FILLED, cv::LINE_AA);
        }
      }
      return img;
    }
    case kBricks: {
      const cv::Vec3f mortar = Near({0.75f, 0.73f, 0.70f}, 0.1f, rng), brick = Near({0.6f, 0.25f, 0.15f}, 0.2f, rng);
      cv::Mat3f img(size, size, mortar);
      const int rows = 2 + 2 * fine, h = std::max(2, size / rows), w = 2 * h, gap = std::max(1, h / 8);
      for (int row = 0; row * h < size; ++row) {
        for (int x0 = (row % 2) * -w / 2; x0 < size; x0 += w) {
          cv::rectangle(img, cv::Rect(x0 + gap, row * h + gap, w - 2 * gap, h - 2 * gap),
                        cv::Scalar(Near(brick, 0.08f, rng)), cv::FILLED);
        }
      }
      return img;
    }
    case kPlaid:
    case kFamilyCount:
      break;
  }
  // Plaid: crossing bands of three colours over a background, semi-transparent.
  cv::Mat3f img(size, size, RandomColour(rng));
  const int bands = 1 + fine;
  for (int k = 0; k < 3; ++k) {
    const cv::Vec3f c = RandomColour(rng);
    const int width = std::max(1, static_cast<int>(s / bands * rng.Uniform(0.1, 0.35)));
    const int offset = static_cast<int>(rng.Uniform(0, s / bands));
    cv::Mat3f layer = img.clone();
    for (int b = 0; b < bands; ++b) {
      const int at = offset + b * size / bands;
      cv::rectangle(layer, cv::Rect(at, 0, width, size), cv::Scalar(c), cv::FILLED);
      cv::rectangle(layer, cv::Rect(0, at, size, width), cv::Scalar(c), cv::FILLED);
    }
    cv::addWeighted(img, 0.4, layer, 0.6, 0.0, img);
  }
  return img;
}

}  // namespace

const std::vector<uint8_t>& TextureImage(int index, int size) {
  if (index < 0 || index >= kTextureCount) {
    throw std::out_of_range("texture " + std::to_string(index) + " does not exist; expected 0.." +
                            std::to_string(kTextureCount - 1));
  }
  if (size < 8 || size > 4096)
    throw std::invalid_argument("texture size " + std::to_string(size) + ": expected 8..4096");
  static std::mutex mutex;
  static std::map<std::pair<int, int>, std::vector<uint8_t>> made;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = made.find({index, size});
  if (it != made.end()) return it->second;
  sim::Rng rng(sim::SplitMix64(0x7e87u + static_cast<uint64_t>(index)));
  const cv::Mat3f image = Make(RecipeOf(index), size, rng);
  std::vector<uint8_t> bytes(static_cast<size_t>(size) * size * 3);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      for (int k = 0; k < 3; ++k) {
        bytes[(static_cast<size_t>(y) * size + x) * 3 + k] =
            static_cast<uint8_t>(std::lround(255.f * std::clamp(image(y, x)[k], 0.f, 1.f)));
      }
    }
  }
  return made.emplace(std::make_pair(index, size), std::move(bytes)).first->second;
}

std::string TextureName(int index) {
  const Recipe r = RecipeOf(index);
  return std::string(kFamilyNames[r.family]) + " " + std::to_string(r.scale) + " (palette " +
         std::to_string(r.palette) + ")";
}

}  // namespace mjbench::perturbations
