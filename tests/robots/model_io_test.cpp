#include "robots/model_io.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace jenga {
namespace {

nlohmann::json default_json() {
  std::ifstream in(asset_path("ur3.json"));
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}

// parsing `doc` must fail with a message that contains every one of `needles`
void expect_error(const nlohmann::json& doc, std::initializer_list<std::string> needles) {
  try {
    parse_arm_model(doc.dump(), "ur3.json");
    FAIL() << "no error for " << doc.dump().substr(0, 80);
  } catch (const ModelError& e) {
    const std::string msg = e.what();
    for (const std::string& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << msg;
  }
}

TEST(ModelIo, DefaultModelLoads) {
  const ArmModel& m = default_arm_model();
  EXPECT_EQ(m.name, "UR3");
  EXPECT_EQ(m.limits[0].torque, 56.0);
  EXPECT_EQ(m.limits[5].torque, 12.0);
  EXPECT_NO_THROW(m.tool("stick"));
  EXPECT_NO_THROW(m.tool("suction"));
  EXPECT_THROW(m.tool("hammer"), std::invalid_argument);
}

TEST(ModelIo, WrongJointCountNamesTheField) {
  auto doc = default_json();
  doc["joints"].erase(5);
  expect_error(doc, {"ur3.json", "joints", "expected 6 joints, got 5"});
}

TEST(ModelIo, NonUnitAxisNamesTheField) {
  auto doc = default_json();
  doc["joints"][1]["axis"] = {-1.2, 0, 0};
  expect_error(doc, {"ur3.json", "joints[1].axis", "not a unit vector"});
}

TEST(ModelIo, MissingFieldNamesIt) {
  auto doc = default_json();
  doc["joints"][3]["limits"].erase("torque");
  expect_error(doc, {"joints[3].limits.torque", "missing field"});
  auto doc2 = default_json();
  doc2.erase("home_flange");
  expect_error(doc2, {"home_flange", "missing field"});
}

TEST(ModelIo, NonNumberAndNegativeMassNameTheField) {
  auto doc = default_json();
  doc["links"][2]["mass"] = "heavy";
  expect_error(doc, {"links[2].mass", "expected a number"});
  auto doc2 = default_json();
  doc2["links"][4]["mass"] = -1.0;
  expect_error(doc2, {"links[4].mass", "must be positive"});
}

TEST(ModelIo, NonOrthonormalHomePoseIsRejected) {
  auto doc = default_json();
  doc["home_tool_seed"][0][0] = 0.5;
  expect_error(doc, {"home_tool_seed", "orthonormal"});
}

TEST(ModelIo, BadJsonAndMissingFile) {
  EXPECT_THROW(parse_arm_model("{not json", "x.json"), ModelError);
  try {
    load_arm_model("/nonexistent/ur3.json");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/ur3.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace jenga
