// The RLBench export (benchmark/rlbench_export.h): the pickle writer against bytes CPython and
// numpy 1.24 wrote (pickletools.optimize(pickle.dumps(value, protocol=3)), Debian 12), RLBench's
// depth and mask packing, episode folders from a small synthetic demo, and the CLI's bad inputs (three
// runs of the binary: 3-6 s on the busy 2-core VM, the rest 0.6 s). The round trip through RLBench's
// loader is python/tests/test_rlbench_export.py.
#include "benchmark/rlbench_export.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "benchmark/pickle.h"
#include "sim/image_io.h"
#include "tests/cli_run.h"

namespace mjbench::benchmark {
namespace {

namespace fs = std::filesystem;
using pickle::Value;

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string Hex(const std::string& bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  for (unsigned char c : bytes) {
    out.push_back(kDigits[c >> 4]);
    out.push_back(kDigits[c & 15]);
  }
  return out;
}

// np.array([1.5, -2.0])
constexpr char kF8[] =
    "8003636e756d70792e636f72652e6d756c746961727261790a5f7265636f6e7374727563740a636e756d70790a6e64617272"
    "61790a4b00854301628752284b014b0285636e756d70790a64747970650a5802000000663889888752284b0358010000003c"
    "4e4e4e4affffffff4affffffff4b007462894310000000000000f83f00000000000000c074622e";
// np.array([[0.25, 1, 2], [3, 4, 5]], np.float32)
constexpr char kF4[] =
    "8003636e756d70792e636f72652e6d756c746961727261790a5f7265636f6e7374727563740a636e756d70790a6e64617272"
    "61790a4b00854301628752284b014b024b0386636e756d70790a64747970650a5802000000663489888752284b0358010000"
    "003c4e4e4e4affffffff4affffffff4b0074628943180000803e0000803f0000004000004040000080400000a04074622e";
// np.array([[1, 2], [3, 250]], np.uint8)
constexpr char kU1[] =
    "8003636e756d70792e636f72652e6d756c746961727261790a5f7265636f6e7374727563740a636e756d70790a6e64617272"
    "61790a4b00854301628752284b014b024b0286636e756d70790a64747970650a5802000000753189888752284b0358010000"
    "007c4e4e4e4affffffff4affffffff4b007462894304010203fa74622e";
// np.array([7, -8], np.int32).reshape(1, 1, 1, 2)
constexpr char kI4[] =
    "8003636e756d70792e636f72652e6d756c746961727261790a5f7265636f6e7374727563740a636e756d70790a6e64617272"
    "61790a4b00854301628752284b01284b014b014b014b0274636e756d70790a64747970650a5802000000693489888752284b"
    "0358010000003c4e4e4e4affffffff4affffffff4b00746289430807000000f8ffffff74622e";
// {'a': None, 'b': [True, False], 'c': 2**64 - 1, 'd': -2**31 - 1, 'e': 300, 'f': 70000, 'g': -1, 'h': 'h\u00e9', 'i':
// 0.1, 'j': [], 'k': [1]}
constexpr char kDict[] =
    "80037d285801000000614e5801000000625d288889655801000000638a09ffffffffffffffff005801000000648a05ffffff"
    "7fff5801000000654d2c015801000000664a701101005801000000674affffffff580100000068580300000068c3a9580100"
    "000069473fb999999999999a58010000006a5d58010000006b5d4b0161752e";
// rlbench.demo.Demo with x = 1.0, y = None
constexpr char kObj[] =
    "800363726c62656e63682e64656d6f0a44656d6f0a29817d28580100000078473ff00000000000005801000000794e75622e";

TEST(Pickle, ArraysAreNumpysOwnBytes) {
  EXPECT_EQ(Hex(pickle::Dumps(Value::Array(std::vector<double>{1.5, -2.0}, {2}))), kF8);
  EXPECT_EQ(Hex(pickle::Dumps(Value::Array(std::vector<float>{0.25f, 1, 2, 3, 4, 5}, {2, 3}))), kF4);
  EXPECT_EQ(Hex(pickle::Dumps(Value::Array(std::vector<uint8_t>{1, 2, 3, 250}, {2, 2}))), kU1);
  EXPECT_EQ(Hex(pickle::Dumps(Value::Array(std::vector<int32_t>{7, -8}, {1, 1, 1, 2}))), kI4);
  // 2,400 bytes of data: BINBYTES with a 4-byte length instead of SHORT_BINBYTES.
  const std::string big = pickle::Dumps(Value::Array(std::vector<double>(300, 0.0), {300}));
  EXPECT_NE(big.find(std::string("B\x60\x09\0\0", 5)), std::string::npos);
  EXPECT_THROW(Value::Array(std::vector<double>{1, 2, 3}, {2, 2}), std::invalid_argument);
}

TEST(Pickle, ScalarsListsDictsAndObjectsAreCPythonsBytes) {
  Value dict = Value::Dict();
  dict.Set("a", Value())
      .Set("b", Value::List({Value::Bool(true), Value::Bool(false)}))
      .Set("c", Value::Unsigned(UINT64_MAX))
      .Set("d", Value::Int(-2147483649LL))
      .Set("e", Value::Int(300))
      .Set("f", Value::Int(70000))
      .Set("g", Value::Int(-1))
      .Set("h", Value::String("h\xc3\xa9"))
      .Set("i", Value::Float(0.1))
      .Set("j", Value::List({}))
      .Set("k", Value::List({Value::Int(1)}));
  EXPECT_EQ(Hex(pickle::Dumps(dict)), kDict);
  Value state = Value::Dict();
  state.Set("x", Value::Float(1.0)).Set("y", Value());
  EXPECT_EQ(Hex(pickle::Dumps(Value::Object("rlbench.demo", "Demo", state))), kObj);
  // CPython appends 1,000 items per APPENDS: 1,001 ints are MARK, 1,000 items, APPENDS, MARK, 1 item,
  // APPENDS.
  std::vector<Value> items;
  for (int i = 0; i < 1001; ++i) items.push_back(Value::Int(i));
  const std::string list = pickle::Dumps(Value::List(items));
  EXPECT_EQ(list.size(), 5510u / 2);  // the length of CPython's pickle of list(range(1001))
  EXPECT_EQ(Hex(list.substr(list.size() - 12)), "e6034de70365284de803652e");
}

TEST(RlbenchExport, DepthIsPackedBetweenNearAndFarIn24Bits) {
  using Pixel = std::array<uint8_t, 3>;
  EXPECT_EQ(PackDepth(0.01f, 0.01, 4.5), (Pixel{0, 0, 0}));
  EXPECT_EQ(PackDepth(4.5f, 0.01, 4.5), (Pixel{255, 255, 255}));
  EXPECT_EQ(PackDepth(9.0f, 0.01, 4.5), (Pixel{255, 255, 255}));  // beyond far: nothing hit
  EXPECT_EQ(PackDepth(0.0f, 0.01, 4.5), (Pixel{0, 0, 0}));
  // 1 m of 0..2: half of 2^24 - 1, rounded up: 0x800000.
  EXPECT_EQ(PackDepth(1.0f, 0.0, 2.0), (Pixel{0x80, 0x00, 0x00}));
  // 0.25 m of 0..1: 4194303.75 rounds to 0x400000.
  EXPECT_EQ(PackDepth(0.25f, 0.0, 1.0), (Pixel{0x40, 0x00, 0x00}));
  EXPECT_EQ(PackMaskId(0x030201), (Pixel{1, 2, 3}));
  EXPECT_EQ(PackMaskId(0), (Pixel{0, 0, 0}));
  EXPECT_THROW(PackMaskId(-1), std::invalid_argument);
  EXPECT_THROW(PackMaskId(1 << 24), std::invalid_argument);
}

// A demo of one action and two observations, one 3x2 camera, without simulating anything.
tasks::Demo SmallDemo() {
  tasks::Demo demo;
  demo.task = "reach_target";
  demo.variation = 3;
  demo.seed = 42;
  demo.instructions = {"reach the red target"};
  demo.actions.push_back(planner::KeyframeAction::FromVector(std::vector<double>{0.2, 0, 1, 0, 1, 0, 0, 1, 1}));
  for (int k = 0; k < 2; ++k) {
    sim::Observation o;
    o.low_dim.joint_positions = Eigen::VectorXd::Constant(7, 0.1 * k);
    o.low_dim.joint_velocities = Eigen::VectorXd::Zero(7);
    sim::CameraFrame f;
    f.camera.name = "front";
    f.camera.width = 3;
    f.camera.height = 2;
    f.camera.fx = f.camera.fy = 2;
    f.camera.cx = 1.5;
    f.camera.cy = 1;
    f.camera.near = 0.01;
    f.camera.far = 4.5;
    for (int p = 0; p < 6; ++p) {
      f.rgb.insert(f.rgb.end(), {static_cast<uint8_t>(10 * p + k), 2, 3});
      f.depth.push_back(0.5f + 0.25f * p);
      f.mask.push_back(p == 5 ? 0x010203 : p);
    }
    f.points.assign(18, 0.0f);
    o.cameras.push_back(f);
    demo.keyframes.push_back(o);
    demo.dense.push_back(o.low_dim);
    demo.dense_time.push_back(0.05 * k);
  }
  demo.keyframe_ticks = {1};
  return demo;
}

TEST(RlbenchExport, AnEpisodeFolderHoldsRlbenchsFiles) {
  const fs::path dir = fs::path(::testing::TempDir()) / "rlbench_export_episode";
  fs::remove_all(dir);
  const tasks::Demo demo = SmallDemo();
  WriteRlbenchEpisode(demo, dir.string());
  for (const char* file : {"low_dim_obs.pkl", "variation_number.pkl", "variation_descriptions.pkl", "front_rgb/0.png",
                           "front_rgb/1.png", "front_depth/1.png", "front_mask/1.png"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / file)) << file;
  }
  EXPECT_FALSE(fs::exists(dir / "wrist_rgb"));  // only the demo's cameras
  const sim::PngImage rgb = sim::ReadPng((dir / "front_rgb/1.png").string());
  ASSERT_EQ(rgb.channels, 3);
  EXPECT_EQ(rgb.samples[3 * 4], 41);
  const sim::PngImage depth = sim::ReadPng((dir / "front_depth/1.png").string());
  const std::array<uint8_t, 3> packed = PackDepth(1.0f, 0.01, 4.5);  // pixel 2
  EXPECT_EQ(depth.samples[6], packed[0]);
  EXPECT_EQ(depth.samples[7], packed[1]);
  EXPECT_EQ(depth.samples[8], packed[2]);
  const sim::PngImage mask = sim::ReadPng((dir / "front_mask/0.png").string());
  EXPECT_EQ(std::vector<uint16_t>(mask.samples.begin() + 15, mask.samples.end()), (std::vector<uint16_t>{3, 2, 1}));
  // variation_number.pkl is the int 3; the Demo pickle starts with protocol 3 and rlbench.demo.Demo.
  EXPECT_EQ(Hex(ReadBytes((dir / "variation_number.pkl").string())), "80034b032e");
  EXPECT_THROW(WriteRlbenchEpisode(demo, dir.string()), std::runtime_error);  // it exists
  tasks::Demo no_actions = demo;
  no_actions.actions.clear();
  EXPECT_THROW(RlbenchDemoValue(no_actions), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(RlbenchExport, EpisodesAreNumberedPerVariationAndNeverOverwritten) {
  const fs::path dir = fs::path(::testing::TempDir()) / "rlbench_export_numbering";
  fs::remove_all(dir);
  fs::create_directories(dir / "demos");
  tasks::Demo demo = SmallDemo();
  tasks::WriteDemo((dir / "demos/episode10.h5").string(), demo);
  tasks::WriteDemo((dir / "demos/episode2.h5").string(), demo);
  demo.variation = 0;
  tasks::WriteDemo((dir / "demos/episode3.h5").string(), demo);
  const std::vector<std::string> files = FindDemoFiles({(dir / "demos").string()});
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(fs::path(files[0]).filename(), "episode2.h5");  // natural order
  EXPECT_EQ(fs::path(files[2]).filename(), "episode10.h5");
  RlbenchExportOptions options;
  options.out = (dir / "out").string();
  const RlbenchExportSummary summary = ExportRlbench(files, options);
  ASSERT_EQ(summary.episode_dirs.size(), 3u);
  EXPECT_EQ(summary.episode_dirs[0], (dir / "out/reach_target/variation3/episodes/episode0").string());
  EXPECT_EQ(summary.episode_dirs[1], (dir / "out/reach_target/variation0/episodes/episode0").string());
  EXPECT_EQ(summary.episode_dirs[2], (dir / "out/reach_target/variation3/episodes/episode1").string());
  EXPECT_TRUE(fs::is_regular_file(dir / "out/reach_target/variation3/variation_descriptions.pkl"));
  EXPECT_FALSE(fs::exists(dir / "out/.mjbench_export"));
  try {
    ExportRlbench({files[0]}, options);
    ADD_FAILURE() << "exported over an existing episode";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("variation3/episodes/episode0 already exists"), std::string::npos) << e.what();
  }
  options.all_variations = true;
  options.out = (dir / "all").string();
  EXPECT_EQ(ExportRlbench(files, options).episode_dirs.back(),
            (dir / "all/reach_target/all_variations/episodes/episode2").string());
  demo.split = "test";
  tasks::WriteDemo((dir / "demos/episode4.h5").string(), demo);
  options.out = (dir / "mixed").string();
  try {
    ExportRlbench(FindDemoFiles({(dir / "demos").string()}), options);
    ADD_FAILURE() << "exported train and test demos into one root";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("episode4.h5' is a test demo but"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(RlbenchExport, CliBadInputsAreOneLineErrorsNamingThem) {
  const fs::path dir = fs::path(::testing::TempDir()) / "rlbench_export_cli";
  fs::remove_all(dir);
  fs::create_directories(dir / "empty");
  const std::string out = " --out " + (dir / "out").string();
  testing::Output r = testing::Mjbench("export --format rlbench --demos " + (dir / "nothing").string() + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.text, "mjbench: --demos '" + (dir / "nothing").string() + "': no such file or folder\n");
  r = testing::Mjbench("export --format robomimic --demos " + (dir / "empty").string() + out);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.text.find("--format: robomimic not in {rlbench}"), std::string::npos) << r.text;
  r = testing::Mjbench("export --format rlbench --demos " + (dir / "empty").string() + out);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.text.find("empty': no demo files (*.h5) in it"), std::string::npos) << r.text;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mjbench::benchmark
