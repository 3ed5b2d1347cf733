// The Flow2Act module (policy/flow2act/register.h): the CLI maps libtorch only when a Flow2Act
// policy is made or training runs, and the module works on its own, loaded into a program that
// links no libtorch (this test links only the loader).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "policy/flow2act/register.h"
#include "tests/cli_run.h"

namespace mjbench::flow2act {
namespace {

using testing::Mjbench;

// The dynamic loader's trace (LD_DEBUG=files) names every shared library a process maps.
bool MapsLibtorch(const std::string& args) {
  const auto out = testing::Shell(std::string("LD_DEBUG=files ") + MJBENCH_CLI + " " + args + " 2>&1");
  return out.text.find("file=libtorch_cpu") != std::string::npos;
}

TEST(Flow2ActModule, CliCommandsWithoutFlow2ActDoNotMapLibtorch) {
  EXPECT_FALSE(MapsLibtorch("--help"));
  EXPECT_FALSE(MapsLibtorch("tasks list"));
  // The policy names are listed all the same.
  const auto help = Mjbench("eval --help");
  EXPECT_NE(help.text.find("flow2act, flowmatch"), std::string::npos) << help.text;
}

TEST(Flow2ActModule, MakingAFlow2ActPolicyLoadsItAndItsErrorsArriveWhole) {
  const auto dir = std::filesystem::temp_directory_path() / ("flow2act_module_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string junk = (dir / "junk.pt").string();
  std::ofstream(junk) << "not a checkpoint";
  const std::string args = "eval --task reach_target --policy flow2act --episodes 1 --checkpoint " + junk + " --out " +
                           (dir / "eval").string();
  EXPECT_TRUE(MapsLibtorch(args));
  const auto out = Mjbench(args);
  EXPECT_NE(out.status, 0);
  EXPECT_NE(out.text.find("checkpoint '" + junk + "': not a readable libtorch archive"), std::string::npos) << out.text;
  std::filesystem::remove_all(dir);
}

TEST(Flow2ActModule, LoadsIntoAProgramWithoutLibtorchAndRefusesOtherNames) {
  const Flow2ActModule& module = LoadFlow2ActModule();
  EXPECT_EQ(module.version, kFlow2ActModuleVersion);
  EXPECT_EQ(&module, &LoadFlow2ActModule());  // loaded once
  try {
    module.make_policy("oracle", {});
    ADD_FAILURE() << "the module made a policy that is not Flow2Act's";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'oracle': not one of Flow2Act's"), std::string::npos) << e.what();
  }
  // A checkpoint that is missing is named.
  policy::PolicyConfig config;
  config.checkpoint = "/nonexistent/checkpoint.pt";
  EXPECT_THROW(module.make_policy("flowmatch", config), std::exception);
}

}  // namespace
}  // namespace mjbench::flow2act
