// Tests of policy/flow2act/safetensors.h and radio.h: the safetensors reader/writer against the
// format (a hand-written file, malformed files), and the RADIO ViT's weight loading, output
// layout and CPE position embedding on a tiny configuration.
//
// Optional, with real weights: MJBENCH_RADIO_WEIGHTS=file.safetensors (scripts/convert_radio.py)
// and, when the converter wrote one, its FILE.reference.safetensors (or MJBENCH_RADIO_REFERENCE)
// are compared against RADIO's own outputs. Timing of the full ViT-B/16 (print only):
//   flow2act_radio_test --gtest_also_run_disabled_tests --gtest_filter='*FullSizeForwardTiming*'
#include <gtest/gtest.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "policy/flow2act/radio.h"
#include "policy/flow2act/safetensors.h"

namespace mjbench::flow2act {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("flow2act_radio_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

bool BitIdentical(const torch::Tensor& a, const torch::Tensor& b) {
  if (a.scalar_type() != b.scalar_type() || a.sizes() != b.sizes()) return false;
  const torch::Tensor ca = a.contiguous(), cb = b.contiguous();
  return std::memcmp(ca.data_ptr(), cb.data_ptr(), ca.numel() * ca.element_size()) == 0;
}

// A file written byte by byte: 8-byte little-endian header length, header, data.
void WriteRaw(const std::string& path, const std::string& header, const std::vector<uint8_t>& data,
              int64_t length_override = -1) {
  std::ofstream out(path, std::ios::binary);
  const uint64_t n = length_override >= 0 ? uint64_t(length_override) : header.size();
  for (int i = 0; i < 8; ++i) out.put(static_cast<char>((n >> (8 * i)) & 0xFF));
  out.write(header.data(), header.size());
  out.write(reinterpret_cast<const char*>(data.data()), data.size());
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<no exception>";
}

#define EXPECT_HAS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "message: " << (haystack)

// ---------------------------------------------------------------------------------------------
// safetensors

TEST(Safetensors, RoundTripIsBitIdenticalAndKeepsMetadata) {
  TempDir dir;
  torch::manual_seed(3);
  std::map<std::string, torch::Tensor> tensors;
  tensors["f64"] = torch::randn({2, 3}, torch::kFloat64);
  tensors["f32"] = torch::randn({4, 1, 5});
  tensors["f32_scalar"] = torch::tensor(2.5f);
  tensors["f32_empty"] = torch::empty({0, 5});
  tensors["f32_strided"] = torch::randn({3, 4}).t();  // non-contiguous: written as a copy
  tensors["f16"] = torch::randn({3, 2}).to(torch::kFloat16);
  tensors["bf16"] = torch::randn({5}).to(torch::kBFloat16);
  tensors["i64"] = torch::tensor({int64_t{1} << 40, int64_t{-7}}, torch::kInt64).view({1, 2});
  tensors["i32"] = torch::randint(-1000, 1000, {3}, torch::kInt32);
  tensors["i16"] = torch::randint(-1000, 1000, {2, 2}, torch::kInt16);
  tensors["i8"] = torch::randint(-100, 100, {6}, torch::kInt8);
  tensors["u8"] = torch::randint(0, 255, {7}, torch::kUInt8);
  tensors["bool"] = torch::rand({2, 3}) > 0.5;
  // A NaN payload survives only a byte copy.
  uint32_t nan_bits = 0x7FC0BEEF;
  float nan_value;
  std::memcpy(&nan_value, &nan_bits, 4);
  tensors["f32"][0][0][0] = nan_value;
  const std::map<std::string, std::string> metadata = {{"format", "pt"},
                                                       {"quote\"back\\slash", "line\nbreak\ttab \x01 \xc3\xa9"}};

  const std::string path = dir.File("round.safetensors");
  WriteSafetensors(path, tensors, metadata);
  std::map<std::string, std::string> read_metadata;
  const auto read = ReadSafetensors(path, &read_metadata);
  ASSERT_EQ(read.size(), tensors.size());
  for (const auto& [key, tensor] : tensors) {
    ASSERT_TRUE(read.count(key)) << key;
    EXPECT_TRUE(BitIdentical(read.at(key), tensor)) << key;
    EXPECT_TRUE(read.at(key).is_contiguous()) << key;
  }
  EXPECT_EQ(read_metadata, metadata);
  // No metadata: none written, none read.
  WriteSafetensors(path, {{"x", torch::ones({2})}});
  ReadSafetensors(path, &read_metadata);
  EXPECT_TRUE(read_metadata.empty());
  EXPECT_FALSE(fs::exists(path + ".tmp." + std::to_string(::getpid())));
}

TEST(Safetensors, WriterLayoutFollowsTheFormat) {
  TempDir dir;
  const std::string path = dir.File("layout.safetensors");
  WriteSafetensors(path, {{"zeta", torch::ones({3})}, {"alpha", torch::zeros({2, 2}, torch::kInt64)}}, {{"k", "v"}});
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GE(bytes.size(), 8u);
  uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | bytes[i];
  EXPECT_EQ(n % 8, 0u);
  EXPECT_EQ(bytes.size(), 8 + n + 4 * 8 + 3 * 4);
  const std::string header(bytes.begin() + 8, bytes.begin() + 8 + n);
  EXPECT_EQ(header.front(), '{');
  EXPECT_LT(header.find("\"alpha\""), header.find("\"zeta\""));  // sorted keys, data in that order
  EXPECT_HAS(header, "\"alpha\":{\"dtype\":\"I64\",\"shape\":[2,2],\"data_offsets\":[0,32]}");
  EXPECT_HAS(header, "\"zeta\":{\"dtype\":\"F32\",\"shape\":[3],\"data_offsets\":[32,44]}");
  EXPECT_HAS(header, "\"__metadata__\":{\"k\":\"v\"}");
  // 1.0f little-endian at the start of zeta's bytes.
  const size_t zeta = 8 + n + 32;
  EXPECT_EQ(bytes[zeta], 0x00);
  EXPECT_EQ(bytes[zeta + 2], 0x80);
  EXPECT_EQ(bytes[zeta + 3], 0x3F);
}

TEST(Safetensors, ReadsAHandWrittenFile) {
  TempDir dir;
  const std::string path = dir.File("hand.safetensors");
  // Keys out of order, data not in key order, whitespace, a \u escape, metadata last, padding.
  const std::string header =
      "{ \"b\": {\"dtype\": \"I32\", \"shape\": [2], \"data_offsets\": [8, 16]},\n"
      "  \"a\\u00e9\": {\"shape\": [2], \"dtype\": \"F32\", \"data_offsets\": [0, 8]},\n"
      "  \"h\": {\"dtype\": \"F16\", \"shape\": [1, 2], \"data_offsets\": [16, 20]},\n"
      "  \"bf\": {\"dtype\": \"BF16\", \"shape\": [], \"data_offsets\": [20, 22]},\n"
      "  \"e\": {\"dtype\": \"U8\", \"shape\": [0, 3], \"data_offsets\": [22, 22]},\n"
      "  \"t\": {\"dtype\": \"BOOL\", \"shape\": [2], \"data_offsets\": [22, 24]},\n"
      "  \"__metadata__\": {\"format\": \"pt\"} }       ";
  const std::vector<uint8_t> data = {
      0x00, 0x00, 0xC0, 0x3F, 0x00, 0x00, 0x00, 0xC0,  // F32 1.5, -2.0
      0x07, 0x00, 0x00, 0x00, 0xFD, 0xFF, 0xFF, 0xFF,  // I32 7, -3
      0x00, 0x3C, 0x00, 0xC0,                          // F16 1.0, -2.0
      0x80, 0x3F,                                      // BF16 1.0
      0x01, 0x00,                                      // BOOL true, false
  };
  WriteRaw(path, header, data);
  std::map<std::string, std::string> metadata;
  const auto t = ReadSafetensors(path, &metadata);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_EQ(metadata, (std::map<std::string, std::string>{{"format", "pt"}}));
  const torch::Tensor a = t.at("a\xc3\xa9");
  EXPECT_EQ(a.scalar_type(), torch::kFloat32);
  EXPECT_EQ(a[0].item<float>(), 1.5f);
  EXPECT_EQ(a[1].item<float>(), -2.0f);
  EXPECT_EQ(t.at("b").scalar_type(), torch::kInt32);
  EXPECT_EQ(t.at("b")[0].item<int>(), 7);
  EXPECT_EQ(t.at("b")[1].item<int>(), -3);
  EXPECT_EQ(t.at("h").scalar_type(), torch::kFloat16);
  EXPECT_EQ(t.at("h").sizes(), (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(t.at("h")[0][0].item<float>(), 1.0f);
  EXPECT_EQ(t.at("h")[0][1].item<float>(), -2.0f);
  EXPECT_EQ(t.at("bf").scalar_type(), torch::kBFloat16);
  EXPECT_EQ(t.at("bf").dim(), 0);
  EXPECT_EQ(t.at("bf").item<float>(), 1.0f);
  EXPECT_EQ(t.at("e").sizes(), (std::vector<int64_t>{0, 3}));
  EXPECT_EQ(t.at("t").scalar_type(), torch::kBool);
  EXPECT_TRUE(t.at("t")[0].item<bool>());
  EXPECT_FALSE(t.at("t")[1].item<bool>());
  // The header alone.
  const SafetensorsHeader h = ReadSafetensorsHeader(path);
  EXPECT_EQ(h.data_offset, 8 + header.size());
  EXPECT_EQ(h.data_size, data.size());
  EXPECT_EQ(h.tensors.at("b").begin, 8u);
  EXPECT_EQ(h.tensors.at("b").dtype, "I32");
}

TEST(Safetensors, MalformedFilesGiveClearErrors) {
  TempDir dir;
  const std::string path = dir.File("bad.safetensors");
  const std::vector<uint8_t> eight(8, 0);
  const auto read_error = [&] { return ErrorOf([&] { ReadSafetensors(path); }); };

  {  // shorter than the length field
    std::ofstream(path, std::ios::binary) << "abc";
    const std::string e = read_error();
    EXPECT_HAS(e, path);
    EXPECT_HAS(e, "truncated");
  }
  {  // length field beyond the file
    WriteRaw(path, "{}", {}, 1000);
    const std::string e = read_error();
    EXPECT_HAS(e, "truncated");
    EXPECT_HAS(e, "1000");
  }
  {  // data section cut short
    WriteRaw(path, R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", {0, 0, 0, 0});
    const std::string e = read_error();
    EXPECT_HAS(e, "'w'");
    EXPECT_HAS(e, "outside the data section of 4 bytes");
  }
  {  // not JSON
    WriteRaw(path, R"({"w": {"dtype": )", eight);
    const std::string e = read_error();
    EXPECT_HAS(e, path);
    EXPECT_HAS(e, "not valid JSON");
  }
  {  // JSON, but not an object
    WriteRaw(path, "[1, 2]", {});
    EXPECT_HAS(read_error(), "must be a JSON object");
  }
  {  // duplicate key
    WriteRaw(
        path,
        R"({"w":{"dtype":"U8","shape":[0],"data_offsets":[0,0]},"w":{"dtype":"U8","shape":[0],"data_offsets":[0,0]}})",
        {});
    EXPECT_HAS(read_error(), "duplicate key \"w\"");
  }
  {  // offsets out of range
    WriteRaw(path, R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,400]}})", eight);
    const std::string e = read_error();
    EXPECT_HAS(e, "tensor 'w'");
    EXPECT_HAS(e, "[0, 400]");
    EXPECT_HAS(e, "outside");
  }
  {  // begin after end
    WriteRaw(path, R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[8,0]}})", eight);
    EXPECT_HAS(read_error(), "outside");
  }
  {  // byte count != shape x dtype size
    WriteRaw(path, R"({"w":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", eight);
    const std::string e = read_error();
    EXPECT_HAS(e, "tensor 'w'");
    EXPECT_HAS(e, "hold 8 bytes but shape [3] x F32 needs 12");
  }
  {  // unknown dtype, and a known one libtorch 1.13 lacks
    WriteRaw(path, R"({"w":{"dtype":"F7","shape":[2],"data_offsets":[0,8]}})", eight);
    EXPECT_HAS(read_error(), "unknown dtype 'F7'");
    WriteRaw(path, R"({"w":{"dtype":"U32","shape":[2],"data_offsets":[0,8]}})", eight);
    EXPECT_HAS(read_error(), "dtype 'U32' is not supported");
  }
  {  // a negative dimension, a missing field
    WriteRaw(path, R"({"w":{"dtype":"F32","shape":[-2],"data_offsets":[0,8]}})", eight);
    EXPECT_HAS(read_error(), "non-negative integer");
    WriteRaw(path, R"({"w":{"dtype":"F32","shape":[2]}})", eight);
    EXPECT_HAS(read_error(), "lacks \"data_offsets\"");
  }
  {  // a hole, an overlap, trailing bytes
    const std::vector<uint8_t> twelve(12, 0);
    WriteRaw(
        path,
        R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},"b":{"dtype":"F32","shape":[1],"data_offsets":[8,12]}})",
        twelve);
    EXPECT_HAS(read_error(), "data bytes [4, 8) belong to no tensor");
    WriteRaw(
        path,
        R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"b":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
        eight);
    EXPECT_HAS(read_error(), "overlap");
    WriteRaw(path, R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", eight);
    EXPECT_HAS(read_error(), "after the last tensor");
  }
  {  // a BOOL byte that is neither 0 nor 1
    WriteRaw(path, R"({"t":{"dtype":"BOOL","shape":[2],"data_offsets":[0,2]}})", {1, 2});
    EXPECT_HAS(read_error(), "'t': BOOL element 1 has byte value 2");
  }
  {  // no file
    const std::string missing = dir.File("missing.safetensors");
    const std::string e = ErrorOf([&] { ReadSafetensors(missing); });
    EXPECT_HAS(e, missing);
    EXPECT_HAS(e, "cannot open");
  }
  EXPECT_THROW(WriteSafetensors(path, {{"c", torch::zeros({2}, torch::kComplexFloat)}}), std::invalid_argument);
  EXPECT_THROW(WriteSafetensors(path, {{"__metadata__", torch::zeros({2})}}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// RADIO ViT

RadioOptions Tiny(bool final_norm = true) {
  RadioOptions o;
  o.dim = 32;
  o.depth = 2;
  o.heads = 2;
  o.mlp_ratio = 4;
  o.num_cls_tokens = 4;
  o.num_registers = 4;
  o.max_grid = 4;  // 64 x 64 px
  o.summary_idxs = {0, 1, 2};
  o.final_norm = final_norm;
  return o;
}

// Every value random and non-trivial (LayerNorms, conditioner and biases included).
void Randomize(RadioVit& model) {
  torch::NoGradGuard no_grad;
  for (auto& [key, t] : RadioStateDict(model)) {
    if (!t.is_floating_point()) continue;
    torch::Tensor v = t;
    if (key.find("norm_std") != std::string::npos) {
      v.copy_(0.2 + 0.1 * torch::rand_like(v));
    } else if (key.find("norm_mean") != std::string::npos) {
      v.copy_(0.4 + 0.2 * torch::rand_like(v));
    } else if (key.find("norm") != std::string::npos && key.find(".weight") != std::string::npos) {
      v.copy_(1.0 + 0.2 * torch::randn_like(v));
    } else {
      v.copy_(0.1 * torch::randn_like(v));
    }
  }
}

TEST(Radio, OptionsDefaultsAreRadioV25B) {
  const RadioOptions o;
  EXPECT_EQ(o.patch_size, 16);
  EXPECT_EQ(o.dim, 768);
  EXPECT_EQ(o.num_skip(), 8);
  EXPECT_EQ(o.summary_dim(), 2304);
  EXPECT_EQ(o.max_grid, 128);
  RadioOptions bad = Tiny();
  bad.heads = 3;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  bad = Tiny();
  bad.summary_idxs = {0, 4};
  EXPECT_THROW(RadioVit{bad}, std::invalid_argument);
}

TEST(Radio, KeyNamesAndShapes) {
  torch::manual_seed(0);
  RadioVit model(Tiny());
  const auto state = RadioStateDict(model);
  const std::map<std::string, std::vector<int64_t>> expected = {
      {"input_conditioner.norm_mean", {3, 1, 1}},
      {"input_conditioner.norm_std", {3, 1, 1}},
      {"patch_generator.embedder.weight", {32, 768}},
      {"patch_generator.pos_embed", {1, 16, 32}},
      {"patch_generator.cls_token.token", {8, 32}},
      {"blocks.0.norm1.weight", {32}},
      {"blocks.0.attn.qkv.weight", {96, 32}},
      {"blocks.0.attn.qkv.bias", {96}},
      {"blocks.0.attn.proj.weight", {32, 32}},
      {"blocks.1.mlp.fc1.weight", {128, 32}},
      {"blocks.1.mlp.fc2.bias", {32}},
      {"norm.weight", {32}},
      {"summary_idxs", {3}},
  };
  for (const auto& [key, shape] : expected) {
    ASSERT_TRUE(state.count(key)) << key;
    EXPECT_EQ(state.at(key).sizes(), shape) << key;
  }
  EXPECT_EQ(state.size(), 5u + 2 * 12 + 2 + 1);  // conditioner 2, patch gen 3, blocks, norm, idxs
  EXPECT_FALSE(RadioStateDict(RadioVit(Tiny(false))).count("norm.weight"));
  RadioOptions with_normalizer = Tiny();
  with_normalizer.feature_normalizer = true;
  const auto state2 = RadioStateDict(RadioVit(with_normalizer));
  EXPECT_EQ(state2.at("feature_normalizer.mean").sizes(), (std::vector<int64_t>{32}));
  EXPECT_EQ(state2.at("feature_normalizer.tx").sizes(), (std::vector<int64_t>{32, 32}));
}

TEST(Radio, LoadedWeightsReproduceTheSourceModel) {
  TempDir dir;
  const std::string path = dir.File("tiny.safetensors");
  torch::manual_seed(1);
  RadioVit source(Tiny());
  Randomize(source);
  WriteSafetensors(path, RadioStateDict(source), RadioMetadata(Tiny()));
  torch::manual_seed(2);
  RadioVit loaded(Tiny());
  source->eval();
  loaded->eval();
  torch::NoGradGuard no_grad;

  const torch::Tensor square = torch::rand({2, 3, 128, 128});
  const torch::Tensor wide = torch::rand({1, 3, 64, 96});
  EXPECT_FALSE(torch::equal(source->forward(square), loaded->forward(square)));
  LoadRadioWeights(loaded, path);
  for (const auto& images : {square, wide}) {
    const RadioOutput a = source->Encode(images);
    const RadioOutput b = loaded->Encode(images);
    EXPECT_TRUE(torch::equal(a.features, b.features));
    EXPECT_TRUE(torch::equal(a.summary, b.summary));
    EXPECT_TRUE(torch::equal(loaded->forward(images), b.features));
    EXPECT_TRUE(torch::equal(loaded->summary(images), b.summary));
  }
  EXPECT_EQ(loaded->forward(square).sizes(), (std::vector<int64_t>{2, 32, 8, 8}));
  EXPECT_EQ(loaded->summary(square).sizes(), (std::vector<int64_t>{2, 96}));
  EXPECT_EQ(loaded->forward(wide).sizes(), (std::vector<int64_t>{1, 32, 4, 6}));
  EXPECT_EQ(loaded->summary(wide).sizes(), (std::vector<int64_t>{1, 96}));

  // A half-precision file loads too (converted to fp32): outputs agree to fp16 rounding.
  std::map<std::string, torch::Tensor> half;
  for (const auto& [key, t] : RadioStateDict(source)) half[key] = t.is_floating_point() ? t.to(torch::kFloat16) : t;
  WriteSafetensors(path, half);
  RadioVit from_half(Tiny());
  from_half->eval();
  LoadRadioWeights(from_half, path);
  EXPECT_EQ(from_half->patch_generator->pos_embed.scalar_type(), torch::kFloat32);
  EXPECT_TRUE(torch::allclose(from_half->forward(square), source->forward(square), 2e-2, 2e-2));
}

TEST(Radio, OutputLayout) {
  torch::manual_seed(4);
  RadioVit model(Tiny());
  Randomize(model);
  model->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor images = torch::rand({2, 3, 48, 80});  // 3 x 5 patches
  const torch::Tensor tokens = model->Tokens(images);
  ASSERT_EQ(tokens.sizes(), (std::vector<int64_t>{2, 8 + 15, 32}));
  const RadioOutput out = model->Encode(images);
  // summary = CLS tokens 0, 1, 2 concatenated (not the 4th CLS, not the registers)
  EXPECT_TRUE(torch::equal(out.summary.slice(1, 0, 32), tokens.select(1, 0)));
  EXPECT_TRUE(torch::equal(out.summary.slice(1, 64, 96), tokens.select(1, 2)));
  // features[:, :, r, c] = token 8 + r * cols + c
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 5; ++c) {
      EXPECT_TRUE(torch::equal(out.features.select(3, c).select(2, r), tokens.select(1, 8 + r * 5 + c)));
    }
  }

  // With a feature normalizer: features = (token - mean) tx^T; the summary is untouched.
  RadioOptions o = Tiny();
  o.feature_normalizer = true;
  torch::manual_seed(4);
  RadioVit normalized(o);
  Randomize(normalized);
  EXPECT_FALSE(torch::equal(normalized->feature_normalizer->tx, torch::eye(32)));
  const torch::Tensor t2 = normalized->Tokens(images);
  const RadioOutput out2 = normalized->Encode(images);
  EXPECT_TRUE(torch::equal(out2.summary.slice(1, 32, 64), t2.select(1, 1)));
  const auto& fn = normalized->feature_normalizer;
  const torch::Tensor want = torch::matmul(t2.select(1, 8 + 1 * 5 + 2) - fn->mean, fn->tx.t());
  EXPECT_TRUE(torch::allclose(out2.features.select(3, 2).select(2, 1), want, 1e-5, 1e-6));
}

TEST(Radio, StrictLoadingNamesTheKeyAndShapes) {
  TempDir dir;
  const std::string path = dir.File("bad.safetensors");
  torch::manual_seed(5);
  RadioVit source(Tiny());
  Randomize(source);
  RadioVit target(Tiny());
  const torch::Tensor before = target->patch_generator->pos_embed.clone();
  const auto good = RadioStateDict(source);
  const auto load_error = [&](const std::map<std::string, torch::Tensor>& tensors,
                              const std::map<std::string, std::string>& metadata = {}) {
    WriteSafetensors(path, tensors, metadata);
    const std::string e = ErrorOf([&] { LoadRadioWeights(target, path); });
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    EXPECT_HAS(e, path);
    return e;
  };

  auto missing = good;
  missing.erase("blocks.1.mlp.fc2.bias");
  std::string e = load_error(missing);
  EXPECT_HAS(e, "missing key 'blocks.1.mlp.fc2.bias'");
  EXPECT_HAS(e, "expected shape [32]");

  auto wrong = good;
  wrong["patch_generator.pos_embed"] = torch::zeros({1, 9, 32});
  e = load_error(wrong);
  EXPECT_HAS(e, "'patch_generator.pos_embed'");
  EXPECT_HAS(e, "expected shape [1, 16, 32], found [1, 9, 32]");

  auto extra = good;
  extra["blocks.2.norm1.weight"] = torch::ones({32});
  e = load_error(extra);
  EXPECT_HAS(e, "unexpected key 'blocks.2.norm1.weight'");
  EXPECT_HAS(e, "[32]");

  auto integer = good;
  integer["blocks.0.norm1.bias"] = torch::zeros({32}, torch::kInt32);
  EXPECT_HAS(load_error(integer), "'blocks.0.norm1.bias'");

  auto idxs = good;
  idxs["summary_idxs"] = torch::tensor({0, 1, 3}, torch::kInt64);
  EXPECT_HAS(load_error(idxs), "'summary_idxs': expected values [0,1,2], found [0,1,3]");

  auto meta = RadioMetadata(Tiny());
  meta["radio.final_norm"] = "false";
  EXPECT_HAS(load_error(good, meta), "radio.final_norm = false but the model has true");

  // None of the failed loads changed anything.
  EXPECT_TRUE(torch::equal(target->patch_generator->pos_embed, before));
}

TEST(Radio, OptionsFromMetadata) {
  TempDir dir;
  const std::string path = dir.File("meta.safetensors");
  RadioOptions o = Tiny(false);
  o.summary_idxs = {0, 2};
  o.cpe_align_corners = true;
  WriteSafetensors(path, {{"x", torch::zeros({1})}}, RadioMetadata(o));
  const RadioOptions r = ReadRadioOptions(path);
  EXPECT_EQ(r.dim, 32);
  EXPECT_EQ(r.depth, 2);
  EXPECT_EQ(r.heads, 2);
  EXPECT_EQ(r.max_grid, 4);
  EXPECT_EQ(r.num_cls_tokens, 4);
  EXPECT_EQ(r.num_registers, 4);
  EXPECT_EQ(r.summary_idxs, (std::vector<int64_t>{0, 2}));
  EXPECT_FALSE(r.final_norm);
  EXPECT_TRUE(r.cpe_align_corners);
  EXPECT_FALSE(r.feature_normalizer);
  EXPECT_DOUBLE_EQ(r.layer_norm_eps, 1e-6);
  auto partial = RadioMetadata(o);
  partial.erase("radio.max_grid");
  WriteSafetensors(path, {{"x", torch::zeros({1})}}, partial);
  EXPECT_HAS(ErrorOf([&] { ReadRadioOptions(path); }), "'radio.max_grid' is missing");
  partial = RadioMetadata(o);
  partial["radio.dim"] = "3x";
  WriteSafetensors(path, {{"x", torch::zeros({1})}}, partial);
  EXPECT_HAS(ErrorOf([&] { ReadRadioOptions(path); }), "'radio.dim' = '3x' is not an integer");
}

TEST(Radio, RejectsBadImages) {
  RadioVit model(Tiny());
  torch::NoGradGuard no_grad;
  const std::string e = ErrorOf([&] { model->forward(torch::rand({1, 3, 100, 128})); });
  EXPECT_HAS(e, "100x128");
  EXPECT_HAS(e, "multiples of the patch size 16");
  EXPECT_THROW(model->forward(torch::rand({1, 3, 64, 72})), std::invalid_argument);
  EXPECT_THROW(model->summary(torch::rand({1, 3, 0, 64})), std::invalid_argument);
  EXPECT_THROW(model->forward(torch::rand({3, 64, 64})), std::invalid_argument);
  EXPECT_THROW(model->forward(torch::rand({1, 4, 64, 64})), std::invalid_argument);
  EXPECT_THROW(model->forward(torch::ones({1, 3, 64, 64}, torch::kUInt8)), std::invalid_argument);
}

// Embedding at the stored grid, computed by hand: conditioning, (c, y, x) patch flattening, the
// linear embedder, the stored position embedding untouched, the 8 prefix tokens in front.
TEST(Radio, EmbeddingAtMaxGridUsesStoredPositionEmbedding) {
  torch::manual_seed(6);
  RadioVit model(Tiny());
  Randomize(model);
  torch::NoGradGuard no_grad;
  auto& pg = model->patch_generator;
  EXPECT_TRUE(torch::equal(pg->PositionEmbedding(4, 4), pg->pos_embed));

  const torch::Tensor image = torch::rand({1, 3, 64, 64});
  const torch::Tensor x = (image - model->input_conditioner->norm_mean) / model->input_conditioner->norm_std;
  const auto xa = x.accessor<float, 4>();
  torch::Tensor patches = torch::zeros({16, 768});
  auto pa = patches.accessor<float, 2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      for (int ch = 0; ch < 3; ++ch)
        for (int y = 0; y < 16; ++y)
          for (int xx = 0; xx < 16; ++xx) pa[r * 4 + c][ch * 256 + y * 16 + xx] = xa[0][ch][r * 16 + y][c * 16 + xx];
  const torch::Tensor expected_patches = torch::matmul(patches, pg->embedder->weight.t()) + pg->pos_embed[0];
  const torch::Tensor tokens = model->Embed(image);
  ASSERT_EQ(tokens.sizes(), (std::vector<int64_t>{1, 24, 32}));
  EXPECT_TRUE(torch::equal(tokens[0].slice(0, 0, 8), pg->cls_token->token));
  EXPECT_TRUE(torch::allclose(tokens[0].slice(0, 8), expected_patches, 1e-5, 1e-5));
}

// PyTorch's bilinear source index, written out: the [out, in] interpolation matrix.
torch::Tensor ResizeMatrix(int64_t in, int64_t out, bool align_corners) {
  torch::Tensor m = torch::zeros({out, in});
  for (int64_t i = 0; i < out; ++i) {
    double src = align_corners ? (out > 1 ? double(i) * double(in - 1) / double(out - 1) : 0.0)
                               : (double(i) + 0.5) * double(in) / double(out) - 0.5;
    src = std::max(src, 0.0);
    const int64_t i0 = std::min<int64_t>(int64_t(std::floor(src)), in - 1);
    const int64_t i1 = std::min<int64_t>(i0 + 1, in - 1);
    const double l = src - double(i0);
    m[i][i0] += 1.0 - l;
    m[i][i1] += l;
  }
  return m;
}

TEST(Radio, PositionEmbeddingResizesThenCropsTopLeft) {
  for (const bool align : {false, true}) {
    RadioOptions o = Tiny();
    o.cpe_align_corners = align;
    torch::manual_seed(7);
    RadioVit model(o);
    torch::NoGradGuard no_grad;
    auto& pg = model->patch_generator;
    const torch::Tensor grid = pg->pos_embed[0].reshape({4, 4, 32});  // [y, x, D]
    for (const auto& [rows, cols] : std::vector<std::pair<int64_t, int64_t>>{{2, 2}, {2, 3}, {3, 1}, {5, 6}}) {
      const int64_t side = std::max(rows, cols);
      const torch::Tensor r = ResizeMatrix(4, side, align);
      const torch::Tensor resized = torch::einsum("ay,yxd,bx->abd", {r, grid, r});  // [side, side, D]
      const torch::Tensor expected = resized.slice(0, 0, rows).slice(1, 0, cols).reshape({1, rows * cols, 32});
      const torch::Tensor got = pg->PositionEmbedding(rows, cols);
      ASSERT_EQ(got.sizes(), expected.sizes());
      EXPECT_TRUE(torch::allclose(got, expected, 1e-5, 1e-6))
          << "align_corners " << align << " grid " << rows << "x" << cols;
    }
    // With align_corners=false a 2x downsampling averages 2x2 blocks of the stored grid.
    if (!align) {
      const torch::Tensor got = pg->PositionEmbedding(2, 2).reshape({2, 2, 32});
      const torch::Tensor block = grid.slice(0, 2, 4).slice(1, 0, 2).mean(std::vector<int64_t>{0, 1});
      EXPECT_TRUE(torch::allclose(got[1][0], block, 1e-5, 1e-6));
    }
  }
}

// With weights converted from the official checkpoint (see docs/radio.md); skipped otherwise.
TEST(Radio, RealWeightsMatchTheConverterReference) {
  const char* weights = std::getenv("MJBENCH_RADIO_WEIGHTS");
  if (!weights || !*weights) GTEST_SKIP() << "set MJBENCH_RADIO_WEIGHTS to a converted RADIO file";
  const RadioOptions options = ReadRadioOptions(weights);
  RadioVit model(options);
  LoadRadioWeights(model, weights);
  model->eval();
  torch::NoGradGuard no_grad;
  const char* ref_env = std::getenv("MJBENCH_RADIO_REFERENCE");
  const std::string ref = ref_env && *ref_env ? ref_env : std::string(weights) + ".reference.safetensors";
  if (!fs::exists(ref)) {
    const RadioOutput out = model->Encode(torch::rand({1, 3, 128, 128}));
    EXPECT_EQ(out.features.sizes(), (std::vector<int64_t>{1, options.dim, 8, 8}));
    EXPECT_EQ(out.summary.size(1), options.summary_dim());
    GTEST_SKIP() << "loaded; no reference file " << ref << " to compare with";
  }
  std::map<std::string, std::string> ref_metadata;
  const auto refs = ReadSafetensors(ref, &ref_metadata);
  // The converter records the tolerance it checked its own emulation to (larger for fp16 files).
  const double tolerance = ref_metadata.count("tolerance") ? std::stod(ref_metadata.at("tolerance")) : 1e-3;
  int compared = 0;
  for (const auto& [name, t] : refs) {
    if (name.rfind("input", 0) != 0) continue;
    const std::string suffix = name.substr(5);  // "input_224x224" -> "_224x224"
    const RadioOutput out = model->Encode(t.to(torch::kFloat32));
    ++compared;
    const torch::Tensor want_f = refs.at("features" + suffix).to(torch::kFloat32);
    const torch::Tensor want_s = refs.at("summary" + suffix).to(torch::kFloat32);
    ASSERT_EQ(out.features.sizes(), want_f.sizes()) << name;
    ASSERT_EQ(out.summary.sizes(), want_s.sizes()) << name;
    const double ef = (out.features - want_f).abs().max().item<double>() / want_f.abs().max().item<double>();
    const double es = (out.summary - want_s).abs().max().item<double>() / want_s.abs().max().item<double>();
    std::printf("%s: max relative error features %.2e, summary %.2e\n", name.c_str(), ef, es);
    EXPECT_LT(ef, tolerance) << name;
    EXPECT_LT(es, tolerance) << name;
  }
  EXPECT_GT(compared, 0) << "no input_* tensors in " << ref;
}

// Print-only: the full ViT-B/16 (random init) on one 128x128 image, fp32, one thread.
TEST(Radio, DISABLED_FullSizeForwardTiming) {
  at::set_num_threads(1);
  torch::manual_seed(0);
  RadioVit model{RadioOptions{}};
  model->eval();
  int64_t params = 0;
  for (const auto& p : model->parameters()) params += p.numel();
  torch::NoGradGuard no_grad;
  const torch::Tensor image = torch::rand({1, 3, 128, 128});
  model->forward(image);  // warm-up
  std::vector<double> ms;
  for (int i = 0; i < 10; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const RadioOutput out = model->Encode(image);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_EQ(out.features.sizes(), (std::vector<int64_t>{1, 768, 8, 8}));
  }
  std::sort(ms.begin(), ms.end());
  std::printf(
      "RADIOv2.5-B layout: %.1fM parameters (%.1fM in the position embedding); 128x128 forward, "
      "1 thread, fp32: median %.1f ms, min %.1f ms, max %.1f ms over %zu runs\n",
      params / 1e6, model->patch_generator->pos_embed.numel() / 1e6, ms[ms.size() / 2], ms.front(), ms.back(),
      ms.size());
}

}  // namespace
}  // namespace mjbench::flow2act
