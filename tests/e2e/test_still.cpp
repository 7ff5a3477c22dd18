// accelcal simulate -> calibrate on readings quantised below one step: every
// pose the simulator made is found (issue 18 item 3). Asserts on the poses
// found only: the calibration itself is tested elsewhere.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "tool_test.hpp"

namespace {

using accelcal_e2e::Outcome;
using accelcal_e2e::slurp;

class Still : public accelcal_e2e::ToolTest {};

// Noise 0.5 mg under an LSB of 3.9 mg: most readings sit on one code for
// seconds, some toggle between two; none of that is motion.
TEST_F(Still, QuantisedBelowOneStepFindsEveryPose) {
  Outcome r = run("simulate --out q.csv --lsb 0.0039 --noise 0.0005 --no-pose-column --seed 3");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::regex made("([0-9]+) poses");
  std::smatch m;
  const std::string said = r.out + r.err;
  ASSERT_TRUE(std::regex_search(said, m, made)) << said;
  const int poses_made = std::stoi(m[1]);
  EXPECT_EQ(poses_made, 20);

  r = run("calibrate --input q.csv --out cal.json");
  int found = -1;
  if (r.code == 0) {
    const auto cal = nlohmann::json::parse(slurp(path("cal.json")));
    found = static_cast<int>(cal.at("pose_list").size());
  } else {
    // Refused for another reason: the message counts the poses it had.
    const std::string text = r.out + r.err;
    ASSERT_TRUE(std::regex_search(text, m, made)) << text;
    found = std::stoi(m[1]);
  }
  EXPECT_EQ(found, poses_made) << r.out << r.err;
  EXPECT_EQ((r.out + r.err).find("never keeps still"), std::string::npos) << r.err;
}

}  // namespace
