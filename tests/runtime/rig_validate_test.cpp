// ValidateRigSource: each mistake is rejected with a message naming the item, field and value.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "myoface/runtime/rig_validate.h"
#include "test_rigs.h"

namespace myoface {
namespace {

struct Case {
  const char* what;
  std::function<void(RigSource*)> spoil;
  std::vector<const char*> message_has;
};

TEST(RigValidate, TheFixtureIsValid) {
  const Status st = ValidateRigSource(test::MakeAllKindsRig());
  EXPECT_TRUE(st.ok()) << st.message();
}

TEST(RigValidate, RejectsEachMistakeWithANamedMessage) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<Case> cases = {
      {"no vertices",
       [](RigSource* r) {
         r->vertices.clear();
         r->triangles.clear();
         r->groups.clear();
         r->feature_points.clear();
       },
       {"no vertices"}},
      {"no muscles",
       [](RigSource* r) {
         r->muscles.clear();
         r->expressions.clear();
       },
       {"no muscles"}},
      {"too many muscles",
       [](RigSource* r) {
         while (r->muscles.size() <= static_cast<size_t>(kMaxMuscles)) {
           MuscleSource m = r->muscles[0];
           m.name = "extra" + std::to_string(r->muscles.size());
           m.mirror_of.clear();
           r->muscles.push_back(m);
         }
       },
       {"muscles", "64"}},
      {"too many feature points",
       [](RigSource* r) {
         while (r->feature_points.size() <= static_cast<size_t>(kMaxLandmarks))
           r->feature_points.push_back(
               {"fp" + std::to_string(r->feature_points.size()), 0, -1, "", false});
       },
       {"feature points", "128"}},
      {"too many expressions",
       [](RigSource* r) {
         while (r->expressions.size() <= static_cast<size_t>(kMaxExpressions))
           r->expressions.push_back({"e" + std::to_string(r->expressions.size()), {}});
       },
       {"expressions", "16"}},
      {"nan vertex", [nan](RigSource* r) { r->vertices[7][1] = nan; }, {"vertex 7", "not finite"}},
      {"triangle index",
       [](RigSource* r) { r->triangles[3][2] = 100000; },
       {"triangle 3", "100000"}},
      {"triangle repeat",
       [](RigSource* r) {
         r->triangles[5] = {4, 9, 4};
       },
       {"triangle 5", "repeated"}},
      {"duplicate triangle",
       [](RigSource* r) {
         r->triangles.push_back({r->triangles[4][2], r->triangles[4][1], r->triangles[4][0]});
       },
       {"same vertices", "triangle 4"}},
      {"zero length",
       [](RigSource* r) { r->muscles[0].insertion = r->muscles[0].attachment; },
       {"linear_L", "zero length"}},
      {"fall_end <= fall_start",
       [](RigSource* r) { r->muscles[1].fall_end = 2.0f; },
       {"geoface_R", "fall_end", "2"}},
      {"geoface zone 90",
       [](RigSource* r) { r->muscles[1].zone_deg = 90.0f; },
       {"geoface_R", "zone_deg", "90"}},
      {"linear zone 0",
       [](RigSource* r) { r->muscles[0].zone_deg = 0.0f; },
       {"linear_L", "zone_deg"}},
      {"nan attachment",
       [nan](RigSource* r) { r->muscles[0].attachment[2] = nan; },
       {"linear_L", "attachment", "not finite"}},
      {"inf fall_end",
       [inf](RigSource* r) { r->muscles[0].fall_end = inf; },
       {"linear_L", "fall_end"}},
      {"radius", [](RigSource* r) { r->muscles[2].radius = -1.0f; }, {"radial", "radius", "-1"}},
      {"semi axes", [](RigSource* r) { r->muscles[3].semi_b = 0.0f; }, {"sphincter", "semi_axes"}},
      {"axis_x parallel",
       [](RigSource* r) {
         r->muscles[3].axis_x = {0, 0, 2};
       },
       {"sphincter", "axis_x", "parallel"}},
      {"range",
       [](RigSource* r) { r->muscles[2].range_lo = 1.0f; },
       {"radial", "range", "lo < hi"}},
      {"rotation without group",
       [](RigSource* r) {
         r->muscles[4].group.clear();
         r->muscles[4].group_mode = GroupMode::kNone;
       },
       {"jaw", "needs a group"}},
      // An empty group compiles to no group, which the .myo loader refuses for a rotation
      // (found by fuzz_rig_json: the source used to pass and the compiled rig not load).
      {"rotation with an empty group",
       [](RigSource* r) {
         for (auto& g : r->groups)
           if (g.name == r->muscles[4].group) g.members.clear();
       },
       {"jaw", "needs a group", "no vertices"}},
      {"rotation exclude",
       [](RigSource* r) { r->muscles[4].group_mode = GroupMode::kExclude; },
       {"jaw", "exclude"}},
      {"rotation zero axis",
       [](RigSource* r) {
         r->muscles[4].axis = {0, 0, 0};
       },
       {"jaw", "axis"}},
      {"rotation zero angle",
       [](RigSource* r) { r->muscles[4].degrees_per_unit = 0.0f; },
       {"jaw", "degrees_per_unit"}},
      {"unknown group",
       [](RigSource* r) { r->muscles[2].group = "nose"; },
       {"radial", "group", "nose"}},
      {"unknown mirror",
       [](RigSource* r) { r->muscles[0].mirror_of = "ghost"; },
       {"linear_L", "mirror_of", "ghost"}},
      {"duplicate muscle",
       [](RigSource* r) { r->muscles[3].name = "radial"; },
       {"radial", "duplicate"}},
      {"long name",
       [](RigSource* r) {
         r->muscles[3].name = std::string(60, 'x');
         r->expressions[2].contractions.pop_back();
       },
       {"muscle 3", "60 bytes", "47"}},
      {"bad au", [](RigSource* r) { r->muscles[0].action_units = {0}; }, {"linear_L", "au"}},
      {"group vertex", [](RigSource* r) { r->groups[1].members[0].first = 5000; }, {"rim", "5000"}},
      {"group weight",
       [](RigSource* r) { r->groups[0].members[3].second = 1.5f; },
       {"upper", "1.5"}},
      {"group duplicate member",
       [](RigSource* r) { r->groups[0].members.push_back(r->groups[0].members[0]); },
       {"upper", "twice"}},
      {"duplicate group",
       [](RigSource* r) { r->groups[1].name = "upper"; },
       {"upper", "duplicate"}},
      {"feature vertex",
       [](RigSource* r) { r->feature_points[2].vertex = 999; },
       {"mouth_right", "999"}},
      {"feature ibug",
       [](RigSource* r) { r->feature_points[2].ibug = 68; },
       {"mouth_right", "ibug", "68"}},
      {"feature ibug twice",
       [](RigSource* r) { r->feature_points[2].ibug = 30; },
       {"mouth_right", "30"}},
      {"duplicate feature",
       [](RigSource* r) { r->feature_points[2].name = "nose"; },
       {"nose", "duplicate"}},
      {"expression unknown muscle",
       [](RigSource* r) {
         r->expressions[1].contractions.push_back({"buccinator", 0.5f});
       },
       {"smile", "buccinator"}},
      {"expression out of range",
       [](RigSource* r) { r->expressions[1].contractions[0].second = 1.2f; },
       {"smile", "linear_L", "1.2"}},
      {"expression nan",
       [nan](RigSource* r) { r->expressions[1].contractions[0].second = nan; },
       {"smile", "linear_L"}},
      {"duplicate expression",
       [](RigSource* r) { r->expressions[2].name = "smile"; },
       {"smile", "duplicate"}},
      {"units too long", [](RigSource* r) { r->units = "millimetres-and-more"; }, {"units"}},
  };
  for (const Case& c : cases) {
    RigSource rig = test::MakeAllKindsRig();
    c.spoil(&rig);
    const Status st = ValidateRigSource(rig);
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << c.what << ": " << st.message();
    for (const char* part : c.message_has)
      EXPECT_NE(std::string(st.message()).find(part), std::string::npos)
          << c.what << ": message \"" << st.message() << "\" lacks \"" << part << "\"";
  }
}

}  // namespace
}  // namespace myoface
