// Rig JSON loader/writer: a valid document loads to the expected RigSource, every broken
// field gives a message naming the file, the field's JSON pointer and the value, and
// WriteRigJson output reads back to an identical RigSource (inline and OBJ meshes).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "myoface/rigc/obj_mesh.h"
#include "myoface/rigc/rig_json.h"

namespace myoface::rigc {
namespace {

using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

// A small valid rig: a unit square (two triangles) plus an apex, one muscle of each kind.
Json ValidRig() {
  return Json::parse(R"({
    "format": "myoface-rig", "version": 1, "name": "tiny", "units": "mm",
    "mesh": {"vertices": [[0,0,0],[1,0,0],[1,1,0],[0,1,0],[0.5,0.5,1]],
             "triangles": [[0,1,2],[0,2,3],[0,1,4]]},
    "vertex_groups": {"jaw": [[0, 1.0], [1, 0.5]]},
    "muscles": [
      {"name": "lin", "kind": "linear", "attachment": [0,0,-1], "insertion": [1,1,0],
       "zone_deg": 40, "fall_start": 1, "fall_end": 2, "range": [0, 1], "au": [12],
       "mirror_of": "geo"},
      {"name": "geo", "kind": "geoface", "attachment": [1,0,-1], "insertion": [0,1,0],
       "zone_deg": 40, "fall_start": 1, "fall_end": 2, "mirror_of": "lin"},
      {"name": "rad", "kind": "radial", "attachment": [0.5,0.5,0], "insertion": [0.5,0.7,0],
       "radius": 0.8},
      {"name": "sph", "kind": "sphincter", "center": [0.5,0.5,0], "axis_x": [1,0,0],
       "normal": [0,0,1], "semi_axes": [0.6, 0.3], "group": "jaw", "group_mode": "exclude"},
      {"name": "rot", "kind": "rotation", "pivot": [0,0,0], "axis": [1,0,0],
       "degrees_per_unit": 10, "group": "jaw"}
    ],
    "feature_points": [
      {"name": "apex", "vertex": 4, "ibug": 30, "fdp": "9.3", "rigid": true},
      {"name": "corner", "vertex": 1}
    ],
    "expressions": [
      {"name": "smile", "contractions": {"lin": 0.5, "rot": 1.0}},
      {"name": "none", "contractions": {}}
    ]
  })");
}

class RigJsonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() /
        ("myoface_rig_json_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }

  fs::path dir_;
};

TEST_F(RigJsonTest, ValidRigLoadsEveryField) {
  RigSource rig;
  Status st = ParseRigJson(ValidRig().dump(), "tiny.json", &rig);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(rig.name, "tiny");
  EXPECT_EQ(rig.units, "mm");
  ASSERT_EQ(rig.vertices.size(), 5u);
  EXPECT_FLOAT_EQ(rig.vertices[4][2], 1.0f);
  ASSERT_EQ(rig.triangles.size(), 3u);
  EXPECT_EQ(rig.triangles[2][2], 4u);
  ASSERT_EQ(rig.groups.size(), 1u);
  EXPECT_EQ(rig.groups[0].members[1].first, 1u);
  EXPECT_FLOAT_EQ(rig.groups[0].members[1].second, 0.5f);
  ASSERT_EQ(rig.muscles.size(), 5u);
  EXPECT_EQ(rig.muscles[0].kind, MuscleKind::kLinear);
  EXPECT_FLOAT_EQ(rig.muscles[0].insertion[1], 1.0f);
  EXPECT_FLOAT_EQ(rig.muscles[0].zone_deg, 40.0f);
  ASSERT_EQ(rig.muscles[0].action_units.size(), 1u);
  EXPECT_EQ(rig.muscles[0].action_units[0], 12);
  EXPECT_EQ(rig.muscles[0].mirror_of, "geo");
  EXPECT_EQ(rig.muscles[1].kind, MuscleKind::kGeoface);
  EXPECT_FLOAT_EQ(rig.muscles[1].range_hi, 1.0f);  // default range [0, 1]
  EXPECT_EQ(rig.muscles[2].kind, MuscleKind::kRadial);
  EXPECT_FLOAT_EQ(rig.muscles[2].radius, 0.8f);
  EXPECT_EQ(rig.muscles[3].kind, MuscleKind::kSphincter);
  EXPECT_FLOAT_EQ(rig.muscles[3].semi_b, 0.3f);
  EXPECT_EQ(rig.muscles[3].group_mode, GroupMode::kExclude);
  EXPECT_EQ(rig.muscles[4].kind, MuscleKind::kRotation);
  EXPECT_EQ(rig.muscles[4].group_mode, GroupMode::kWeight);  // default mode with a group
  EXPECT_FLOAT_EQ(rig.muscles[4].degrees_per_unit, 10.0f);
  ASSERT_EQ(rig.feature_points.size(), 2u);
  EXPECT_EQ(rig.feature_points[0].ibug, 30);
  EXPECT_EQ(rig.feature_points[0].fdp, "9.3");
  EXPECT_TRUE(rig.feature_points[0].rigid);
  EXPECT_EQ(rig.feature_points[1].ibug, -1);
  EXPECT_FALSE(rig.feature_points[1].rigid);
  ASSERT_EQ(rig.expressions.size(), 2u);
  ASSERT_EQ(rig.expressions[0].contractions.size(), 2u);
  EXPECT_EQ(rig.expressions[0].contractions[1].first, "rot");  // file order kept
  EXPECT_TRUE(rig.expressions[1].contractions.empty());
}

// One broken field per case: the message must name the origin, the pointer and a word
// about the problem or the offending value.
struct BadField {
  const char* pointer;   // where to change the valid document
  const char* value;     // new JSON value, or nullptr to delete the field
  const char* expected;  // text the message must contain besides file and pointer
};

class RigJsonBadField : public ::testing::TestWithParam<BadField> {};

TEST_P(RigJsonBadField, MessageNamesFileFieldAndValue) {
  const BadField& c = GetParam();
  Json doc = ValidRig();
  const Json::json_pointer ptr(c.pointer);
  if (c.value) {
    doc[ptr] = Json::parse(c.value);
  } else {
    doc[ptr.parent_pointer()].erase(ptr.back());
  }
  RigSource rig;
  Status st = ParseRigJson(doc.dump(), "bad_rig.json", &rig);
  ASSERT_FALSE(st.ok()) << "accepted " << c.pointer << " = " << (c.value ? c.value : "(deleted)");
  const std::string msg = st.message();
  EXPECT_NE(msg.find("bad_rig.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find(c.pointer), std::string::npos) << msg;
  EXPECT_NE(msg.find(c.expected), std::string::npos) << msg;
  EXPECT_TRUE(rig.muscles.empty()) << "a failed load leaves the output empty";
}

INSTANTIATE_TEST_SUITE_P(
    Fields, RigJsonBadField,
    ::testing::Values(
        BadField{"/format", "\"other\"", "\"other\""}, BadField{"/format", nullptr, "missing"},
        BadField{"/version", "2", "2"}, BadField{"/version", "\"1\"", "unsupported version"},
        BadField{"/name", "7", "expected a string"}, BadField{"/name", "\"\"", "empty"},
        BadField{"/name", "\"a-name-that-is-much-longer-than-forty-seven-bytes-long\"", "limit"},
        BadField{"/units", "[]", "expected a string"},
        BadField{"/colour", "\"red\"", "unknown field"}, BadField{"/mesh", nullptr, "missing"},
        BadField{"/mesh/vertices/2", "[1, 2]", "[x, y, z]"},
        BadField{"/mesh/vertices/2/1", "\"y\"", "\"y\""},
        BadField{"/mesh/triangles/1/2", "5", "out of range"},
        BadField{"/mesh/triangles/1/2", "1.5", "expected an integer"},
        BadField{"/mesh/triangles/0", "[0, 1]", "[a, b, c]"},
        BadField{"/mesh/triangles", "[]", "no triangles"},
        BadField{"/vertex_groups/jaw/1/1", "1.5", "1.5"},
        BadField{"/vertex_groups/jaw/0/0", "9", "9"},
        BadField{"/vertex_groups/jaw/1", "[0, 0.25]", "twice"},
        BadField{"/muscles", "[]", "at least one muscle"},
        BadField{"/muscles/0/kind", "\"elastic\"", "\"elastic\""},
        BadField{"/muscles/0/kind", nullptr, "missing"},
        BadField{"/muscles/0/zone_deg", "\"wide\"", "\"wide\""},
        BadField{"/muscles/0/zone_deg", nullptr, "missing"},
        BadField{"/muscles/0/fall_end", "1e300", "float range"},
        BadField{"/muscles/0/insertion", "[1, 1]", "[x, y, z]"},
        BadField{"/muscles/0/radius", "1", "not a field of kind \"linear\""},
        BadField{"/muscles/0/range", "[1, 0]", "lo < hi"},
        BadField{"/muscles/0/au/0", "\"AU12\"", "\"AU12\""},
        BadField{"/muscles/0/mirror_of", "\"nobody\"", "\"nobody\""},
        BadField{"/muscles/1/name", "\"lin\"", "duplicate"},
        BadField{"/muscles/2/radius", nullptr, "missing"},
        BadField{"/muscles/3/semi_axes", "[0.6]", "[a, b]"},
        BadField{"/muscles/3/group_mode", "\"mask\"", "\"mask\""},
        BadField{"/muscles/3/group", "\"lips\"", "\"lips\""},
        BadField{"/muscles/4/group", nullptr, "missing"},
        BadField{"/muscles/4/group_mode", "\"exclude\"", "weight"},
        BadField{"/feature_points/0/vertex", "5", "out of range"},
        BadField{"/feature_points/0/vertex", "-1", "-1"},
        BadField{"/feature_points/0/ibug", "68", "68"},
        BadField{"/feature_points/0/rigid", "\"yes\"", "\"yes\""},
        BadField{"/feature_points/1/name", "\"apex\"", "duplicate"},
        BadField{"/feature_points/0/eye", "1", "unknown field"},
        BadField{"/expressions/0/contractions/lin", "1.5", "range"},
        BadField{"/expressions/0/contractions/ghost", "0.5", "\"ghost\""},
        BadField{"/expressions/0/contractions/lin", "\"half\"", "\"half\""},
        BadField{"/expressions/1/name", "\"smile\"", "duplicate"},
        BadField{"/feature_points/0/fdp", "\"10.10.10\"", "longer than"},
        BadField{"/units", "\"millimetres-long\"", "longer than"},
        BadField{"/muscles/0/au", "[1, 2, 3, 4, 5, 6, 7, 8, 9]", "limit"}));

// Semantic checks live in the runtime's ValidateRigSource(); the loader runs it and
// prefixes the file name.
TEST(RigJsonValidation, ZeroLengthMuscleIsRejectedWithFileAndMuscle) {
  Json doc = ValidRig();
  doc["muscles"][0]["insertion"] = doc["muscles"][0]["attachment"];
  RigSource rig;
  Status st = ParseRigJson(doc.dump(), "degenerate.json", &rig);
  ASSERT_FALSE(st.ok());
  const std::string msg = st.message();
  EXPECT_NE(msg.find("degenerate.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("lin"), std::string::npos) << msg;
}

TEST_F(RigJsonTest, InvalidJsonSyntaxNamesFileAndLine) {
  RigSource rig;
  Status st =
      ParseRigJson("{\n  \"format\": \"myoface-rig\",\n  \"version\": 1,,\n}", "syntax.json", &rig);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.code(), StatusCode::kParseError);
  const std::string msg = st.message();
  EXPECT_NE(msg.find("syntax.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
}

TEST_F(RigJsonTest, MissingFileIsNotFound) {
  RigSource rig;
  Status st = LoadRigJson((dir_ / "absent.json").string(), &rig);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(std::string(st.message()).find("absent.json"), std::string::npos);
}

TEST_F(RigJsonTest, ObjMeshIsReadRelativeToTheJsonAndFanTriangulated) {
  fs::create_directories(dir_ / "sub");
  // A pentagon (fan: 0 1 2, 0 2 3, 0 3 4) and a triangle, with normals/uvs to ignore.
  Write("sub/face.obj",
        "# test\nv 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nv 0.5 0.5 2\n"
        "vn 0 0 1\nvt 0 0\nf 1/1/1 2/1/1 3/1/1 4/1/1 5/1/1\nf 1 2 6\n");
  Json doc = ValidRig();
  doc["mesh"] = {{"obj", "face.obj"}};
  doc["feature_points"][0]["vertex"] = 5;
  const std::string path = Write("sub/rig.json", doc.dump());
  RigSource rig;
  std::vector<std::string> files;
  Status st = LoadRigJson(path, &rig, &files);
  ASSERT_TRUE(st.ok()) << st.message();
  ASSERT_EQ(rig.vertices.size(), 6u);
  EXPECT_FLOAT_EQ(rig.vertices[2][0], 2.0f);
  EXPECT_FLOAT_EQ(rig.vertices[5][2], 2.0f);
  const std::vector<std::array<uint32_t, 3>> expected = {
      {0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 1, 5}};
  EXPECT_EQ(rig.triangles, expected);
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[1], (dir_ / "sub" / "face.obj").string());
}

TEST_F(RigJsonTest, MissingObjNamesJsonFieldAndObjPath) {
  Json doc = ValidRig();
  doc["mesh"] = {{"obj", "nowhere.obj"}};
  RigSource rig;
  Status st = LoadRigJson(Write("rig.json", doc.dump()), &rig);
  ASSERT_FALSE(st.ok());
  const std::string msg = st.message();
  EXPECT_NE(msg.find("/mesh/obj"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nowhere.obj"), std::string::npos) << msg;
}

TEST_F(RigJsonTest, ObjFaceWithBadIndexIsAnError) {
  Write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  std::vector<Vec3f> v;
  std::vector<std::array<uint32_t, 3>> t;
  Status st = ReadObjMesh((dir_ / "bad.obj").string(), &v, &t);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(std::string(st.message()).find("bad.obj"), std::string::npos) << st.message();
}

void ExpectSameRig(const RigSource& a, const RigSource& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.units, b.units);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.triangles, b.triangles);
  ASSERT_EQ(a.groups.size(), b.groups.size());
  for (size_t i = 0; i < a.groups.size(); ++i) {
    EXPECT_EQ(a.groups[i].name, b.groups[i].name);
    EXPECT_EQ(a.groups[i].members, b.groups[i].members);
  }
  ASSERT_EQ(a.muscles.size(), b.muscles.size());
  for (size_t i = 0; i < a.muscles.size(); ++i) {
    const MuscleSource &x = a.muscles[i], &y = b.muscles[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.range_lo, y.range_lo);
    EXPECT_EQ(x.range_hi, y.range_hi);
    EXPECT_EQ(x.action_units, y.action_units);
    EXPECT_EQ(x.mirror_of, y.mirror_of);
    EXPECT_EQ(x.group, y.group);
    EXPECT_EQ(x.group_mode, y.group_mode);
    EXPECT_EQ(x.attachment, y.attachment);
    EXPECT_EQ(x.insertion, y.insertion);
    EXPECT_EQ(x.zone_deg, y.zone_deg);
    EXPECT_EQ(x.fall_start, y.fall_start);
    EXPECT_EQ(x.fall_end, y.fall_end);
    EXPECT_EQ(x.radius, y.radius);
    EXPECT_EQ(x.center, y.center);
    EXPECT_EQ(x.axis_x, y.axis_x);
    EXPECT_EQ(x.normal, y.normal);
    EXPECT_EQ(x.semi_a, y.semi_a);
    EXPECT_EQ(x.semi_b, y.semi_b);
    EXPECT_EQ(x.pivot, y.pivot);
    EXPECT_EQ(x.axis, y.axis);
    EXPECT_EQ(x.degrees_per_unit, y.degrees_per_unit);
  }
  ASSERT_EQ(a.feature_points.size(), b.feature_points.size());
  for (size_t i = 0; i < a.feature_points.size(); ++i) {
    EXPECT_EQ(a.feature_points[i].name, b.feature_points[i].name);
    EXPECT_EQ(a.feature_points[i].vertex, b.feature_points[i].vertex);
    EXPECT_EQ(a.feature_points[i].ibug, b.feature_points[i].ibug);
    EXPECT_EQ(a.feature_points[i].fdp, b.feature_points[i].fdp);
    EXPECT_EQ(a.feature_points[i].rigid, b.feature_points[i].rigid);
  }
  ASSERT_EQ(a.expressions.size(), b.expressions.size());
  for (size_t i = 0; i < a.expressions.size(); ++i) {
    EXPECT_EQ(a.expressions[i].name, b.expressions[i].name);
    EXPECT_EQ(a.expressions[i].contractions, b.expressions[i].contractions);
  }
}

TEST_F(RigJsonTest, WriteThenReadGivesTheSameRigInline) {
  RigSource rig;
  ASSERT_TRUE(ParseRigJson(ValidRig().dump(), "tiny.json", &rig).ok());
  // Values that have no short exact decimal form must survive too.
  rig.vertices[4] = {0.1f, 1.0f / 3.0f, -2.7182817f};
  const std::string path = (dir_ / "out.json").string();
  Status st = WriteRigJson(rig, path);
  ASSERT_TRUE(st.ok()) << st.message();
  RigSource back;
  st = LoadRigJson(path, &back);
  ASSERT_TRUE(st.ok()) << st.message();
  ExpectSameRig(rig, back);
}

TEST_F(RigJsonTest, WriteThenReadGivesTheSameRigWithObj) {
  RigSource rig;
  ASSERT_TRUE(ParseRigJson(ValidRig().dump(), "tiny.json", &rig).ok());
  fs::create_directories(dir_ / "meshes");
  const std::string path = (dir_ / "out.json").string();
  Status st = WriteRigJson(rig, path, RigJsonMesh{(dir_ / "meshes" / "m.obj").string()});
  ASSERT_TRUE(st.ok()) << st.message();
  std::ifstream in(path);
  const Json doc = Json::parse(in);
  EXPECT_EQ(doc["mesh"]["obj"], "meshes/m.obj");  // relative to the JSON's folder
  RigSource back;
  st = LoadRigJson(path, &back);
  ASSERT_TRUE(st.ok()) << st.message();
  ExpectSameRig(rig, back);
}

TEST(FloatToText, ShortestExactForm) {
  EXPECT_EQ(FloatToText(0.1f), "0.1");
  EXPECT_EQ(FloatToText(-1.57f), "-1.57");
  EXPECT_EQ(FloatToText(3.0f), "3");
  const float third = 1.0f / 3.0f;
  EXPECT_EQ(std::strtof(FloatToText(third).c_str(), nullptr), third);
}

}  // namespace
}  // namespace myoface::rigc
