// The main of every sim, planner, task and benchmark test binary: GoogleTest, plus a listener
// that fails any test during which MuJoCo printed a warning (contact buffer full, bad qacc,
// an unstable simulation...). A warning the harness handles (a diverging episode recorded as a
// failure) is still a warning: a test that provokes one on purpose says so with
// mjbench::testing::ExpectMujocoWarnings.
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "sim/mujoco_guard.h"
#include "tests/mujoco_warning_check.h"

namespace mjbench::testing {
namespace {

long expected_from = -1;  // warnings count at ExpectMujocoWarnings(), -1: none expected in this test

class FailOnMujocoWarning : public ::testing::EmptyTestEventListener {
 public:
  void OnTestStart(const ::testing::TestInfo&) override {
    at_start_ = sim::MujocoWarningsSoFar();
    expected_from = -1;
  }
  void OnTestEnd(const ::testing::TestInfo& info) override {
    std::string message;
    const long now = sim::MujocoWarningsSoFar(&message);
    const long unexpected = expected_from < 0 ? now - at_start_ : expected_from - at_start_;
    if (unexpected > 0) {
      std::fprintf(stderr, "%s.%s: %ld MuJoCo warning(s) (last: %s)\n", info.test_suite_name(), info.name(), unexpected,
                   message.c_str());
      failed_ = true;
    }
  }
  bool failed() const { return failed_; }

 private:
  long at_start_ = 0;
  bool failed_ = false;
};

}  // namespace

void ExpectMujocoWarnings() {
  if (expected_from < 0) expected_from = sim::MujocoWarningsSoFar();
}

}  // namespace mjbench::testing

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  auto* check = new mjbench::testing::FailOnMujocoWarning;
  ::testing::UnitTest::GetInstance()->listeners().Append(check);  // GoogleTest owns it
  const int result = RUN_ALL_TESTS();
  if (result == 0 && check->failed()) {
    std::fprintf(stderr, "FAILED: MuJoCo warned during the tests above\n");
    return 1;
  }
  return result;
}
