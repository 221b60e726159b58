// Parke–Waters importer: structure of the imported rig and rejection of malformed files
// (each broken copy, made in a temp dir at test time, must give an error naming the file
// and line; no input crashes the importer). Reads MYOFACE_WATERS_DIR; skips if absent.
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "myoface/rigc/waters_import.h"

namespace myoface::rigc {
namespace {

namespace fs = std::filesystem;

const char* const kFiles[] = {"faceline.dat", "index.dat", "muscle.dat", "expression-macros.dat"};

bool HaveWaters() {
  for (const char* f : kFiles)
    if (!fs::exists(fs::path(MYOFACE_WATERS_DIR) / f)) return false;
  return true;
}

#define REQUIRE_WATERS()                                                         \
  if (!HaveWaters())                                                             \
  GTEST_SKIP() << "Parke-Waters reference data not found in " MYOFACE_WATERS_DIR \
                  " (configure with -DMYOFACE_WATERS_DIR=...)"

std::vector<std::string> ReadLines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

void WriteLines(const fs::path& p, const std::vector<std::string>& lines) {
  std::ofstream out(p, std::ios::trunc);
  for (const auto& l : lines) out << l << "\n";
}

// A fresh copy of the reference folder per test (never written back).
class WatersCopy : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!HaveWaters()) return;
    dir_ = fs::temp_directory_path() /
           (std::string("myoface_waters_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    for (const char* f : kFiles) fs::copy_file(fs::path(MYOFACE_WATERS_DIR) / f, dir_ / f);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  // Applies `edit` to one file's lines, imports, and returns the error message.
  template <typename Edit>
  std::string BreakAndImport(const char* file, Edit edit) {
    auto lines = ReadLines(dir_ / file);
    edit(lines);
    WriteLines(dir_ / file, lines);
    RigSource rig;
    Status st = ImportWaters(dir_.string(), &rig);
    EXPECT_FALSE(st.ok()) << "broken " << file << " was accepted";
    EXPECT_TRUE(rig.vertices.empty()) << "a failed import leaves the output empty";
    return st.message();
  }

  fs::path dir_;
};

TEST(WatersImport, MeshCountsAndNames) {
  REQUIRE_WATERS();
  RigSource rig;
  Status st = ImportWaters(MYOFACE_WATERS_DIR, &rig);
  ASSERT_TRUE(st.ok()) << st.message();
  // Counts stated by the reference README.
  EXPECT_EQ(rig.vertices.size(), 478u);
  EXPECT_EQ(rig.triangles.size(), 876u);
  ASSERT_EQ(rig.muscles.size(), 18u);
  for (const auto& m : rig.muscles) {
    EXPECT_EQ(m.kind, MuscleKind::kGeoface) << m.name;
    EXPECT_FALSE(m.mirror_of.empty()) << m.name << " has a Left/Right twin";
  }
  EXPECT_EQ(rig.muscles[0].name, "Left_Zygomatic_Major");
  EXPECT_EQ(rig.muscles[1].name, "Right_Zygomatic_Major");
  EXPECT_EQ(rig.muscles[0].mirror_of, "Right_Zygomatic_Major");
  const std::vector<std::string> names = {"Happiness", "Anger", "Surprise",
                                          "Sadness",   "Fear",  "Disgust"};
  ASSERT_EQ(rig.expressions.size(), names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(rig.expressions[i].name, names[i]);
    EXPECT_EQ(rig.expressions[i].contractions.size(), 18u) << names[i];
  }
}

TEST(WatersImport, MuscleEndsAndContractionsComeFromTheFiles) {
  REQUIRE_WATERS();
  RigSource rig;
  ASSERT_TRUE(ImportWaters(MYOFACE_WATERS_DIR, &rig).ok());
  // Independent reading of muscle.dat's first record: name, head, tail, fs fe zone clamp.
  std::ifstream in(fs::path(MYOFACE_WATERS_DIR) / "muscle.dat");
  int count = 0;
  std::string name;
  float head[3], tail[3], fs_, fe, zone, clamp;
  in >> count >> name >> head[0] >> head[1] >> head[2] >> tail[0] >> tail[1] >> tail[2] >> fs_ >>
      fe >> zone >> clamp;
  ASSERT_TRUE(in.good());
  const MuscleSource& m = rig.muscles[0];
  EXPECT_EQ(m.name, name);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(m.insertion[k], head[k]) << "head = insertion";
    EXPECT_EQ(m.attachment[k], tail[k]) << "tail = attachment";
  }
  EXPECT_EQ(m.fall_start, fs_);
  EXPECT_EQ(m.fall_end, fe);
  EXPECT_EQ(m.zone_deg, zone);
  // Every expression value lies in the muscle range (the solver bounds).
  for (const auto& x : rig.expressions)
    for (const auto& [muscle, v] : x.contractions) {
      EXPECT_GE(v, 0.0f);
      EXPECT_LE(v, rig.muscles[0].range_hi) << x.name << " " << muscle;
    }
}

TEST(WatersImport, FullFaceIsSymmetricWeldedAndConsistentlyWound) {
  REQUIRE_WATERS();
  RigSource rig;
  ASSERT_TRUE(ImportWaters(MYOFACE_WATERS_DIR, &rig).ok());
  std::set<std::array<float, 3>> positions;
  for (const auto& v : rig.vertices) {
    EXPECT_TRUE(positions.insert(v).second) << "welding leaves no duplicate positions";
  }
  for (const auto& v : rig.vertices) {
    std::array<float, 3> m = {v[0] == 0.0f ? 0.0f : -v[0], v[1], v[2]};
    EXPECT_TRUE(positions.count(m)) << "mirror of (" << v[0] << "," << v[1] << "," << v[2] << ")";
  }
  // Consistent orientation: in a consistently wound surface each directed edge is used
  // by at most one triangle. Keeping the mirrored winding would break this along x = 0.
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (const auto& t : rig.triangles) {
    EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) << "degenerate triangle";
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [edge, n] : directed)
    EXPECT_EQ(n, 1) << "edge " << edge.first << "->" << edge.second;
  // Every vertex is used by some triangle.
  std::vector<bool> used(rig.vertices.size(), false);
  for (const auto& t : rig.triangles)
    for (uint32_t v : t) used[v] = true;
  for (size_t i = 0; i < used.size(); ++i) EXPECT_TRUE(used[i]) << "vertex " << i;
}

TEST_F(WatersCopy, MissingFileIsNamed) {
  REQUIRE_WATERS();
  fs::remove(dir_ / "muscle.dat");
  RigSource rig;
  Status st = ImportWaters(dir_.string(), &rig);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(std::string(st.message()).find("muscle.dat"), std::string::npos) << st.message();
}

TEST_F(WatersCopy, VertexCountTooLargeIsTruncation) {
  REQUIRE_WATERS();
  size_t n = 0;
  std::string msg = BreakAndImport("faceline.dat", [&](std::vector<std::string>& l) {
    n = l.size();
    l[0] = std::to_string(std::stoi(l[0]) + 1);
  });
  // The missing vertex would be on the line after the last one.
  EXPECT_NE(msg.find("faceline.dat:" + std::to_string(n + 1) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("end of file"), std::string::npos) << msg;
}

TEST_F(WatersCopy, VertexCountTooSmallBreaksTheIndices) {
  REQUIRE_WATERS();
  // Records past the count are ignored (as the original program did), so the polygons
  // that use the last vertex now refer to a vertex that does not exist.
  std::string msg = BreakAndImport("faceline.dat", [&](std::vector<std::string>& l) {
    l[0] = std::to_string(std::stoi(l[0]) - 1);
  });
  EXPECT_NE(msg.find("index.dat:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
}

TEST_F(WatersCopy, BadNumberNamesLine) {
  REQUIRE_WATERS();
  std::string msg = BreakAndImport("faceline.dat", [](std::vector<std::string>& l) {
    l[4] = "  1.2.3  -2.0  8.0";  // line 5
  });
  EXPECT_NE(msg.find("faceline.dat:5:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1.2.3"), std::string::npos) << msg;
}

TEST_F(WatersCopy, IndexOutOfRangeNamesLine) {
  REQUIRE_WATERS();
  std::string msg = BreakAndImport("index.dat", [](std::vector<std::string>& l) {
    l[9] = "1  2  3  999";  // line 10
  });
  EXPECT_NE(msg.find("index.dat:10:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("999"), std::string::npos) << msg;
}

TEST_F(WatersCopy, ZeroIndexIsOutOfRange) {
  REQUIRE_WATERS();
  std::string msg = BreakAndImport("index.dat", [](std::vector<std::string>& l) {
    l[2] = "1000 0 2 3";  // line 3: indices are 1-based
  });
  EXPECT_NE(msg.find("index.dat:3:"), std::string::npos) << msg;
}

TEST_F(WatersCopy, NonIntegerIndexNamesLine) {
  REQUIRE_WATERS();
  std::string msg = BreakAndImport("index.dat", [](std::vector<std::string>& l) {
    l[6] = "1 2.5 3 4";  // line 7
  });
  EXPECT_NE(msg.find("index.dat:7:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("2.5"), std::string::npos) << msg;
}

TEST_F(WatersCopy, TruncatedIndexFile) {
  REQUIRE_WATERS();
  std::string msg = BreakAndImport("index.dat", [](std::vector<std::string>& l) {
    l.resize(50);  // 49 polygons of the declared count
  });
  EXPECT_NE(msg.find("index.dat:51:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("end of file"), std::string::npos) << msg;
}

TEST_F(WatersCopy, TruncatedMuscleFile) {
  REQUIRE_WATERS();
  size_t cut = 0;
  std::string msg = BreakAndImport("muscle.dat", [&](std::vector<std::string>& l) {
    cut = l.size() / 2;
    l.resize(cut);
  });
  EXPECT_NE(msg.find("muscle.dat:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("end of file"), std::string::npos) << msg;
}

TEST_F(WatersCopy, MuscleBadNumberNamesLine) {
  REQUIRE_WATERS();
  int line = 0;
  std::string msg = BreakAndImport("muscle.dat", [&](std::vector<std::string>& l) {
    // The first line that starts with a number after the header: the first head line.
    for (size_t i = 1; i < l.size(); ++i)
      if (l[i].find_first_of("-0123456789") == l[i].find_first_not_of(" \t") &&
          l[i].find_first_not_of(" \t") != std::string::npos) {
        l[i] = "-1.57 abc 7.82";
        line = static_cast<int>(i) + 1;
        break;
      }
  });
  EXPECT_NE(msg.find("muscle.dat:" + std::to_string(line) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("abc"), std::string::npos) << msg;
}

TEST_F(WatersCopy, MuscleCountTooLargeIsTruncation) {
  REQUIRE_WATERS();
  std::string msg = BreakAndImport("muscle.dat", [](std::vector<std::string>& l) { l[0] = "19"; });
  EXPECT_NE(msg.find("muscle.dat:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("end of file"), std::string::npos) << msg;
}

TEST_F(WatersCopy, UnknownMuscleInExpressionNamesLine) {
  REQUIRE_WATERS();
  std::string msg = BreakAndImport("expression-macros.dat", [](std::vector<std::string>& l) {
    l[3] = "Left_Nose_Wiggle 0.00\tRight_Angular_Depressor 0.00";  // line 4
  });
  EXPECT_NE(msg.find("expression-macros.dat:4:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Left_Nose_Wiggle"), std::string::npos) << msg;
}

TEST_F(WatersCopy, ExpressionBadValueNamesLine) {
  REQUIRE_WATERS();
  std::string msg = BreakAndImport("expression-macros.dat", [](std::vector<std::string>& l) {
    l[2] = "Left_Zygomatic_Major 1,10\tRight_Zygomatic_Major 1.00";  // line 3
  });
  EXPECT_NE(msg.find("expression-macros.dat:3:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1,10"), std::string::npos) << msg;
}

TEST_F(WatersCopy, ExpressionCountTooLargeIsTruncation) {
  REQUIRE_WATERS();
  std::string msg =
      BreakAndImport("expression-macros.dat", [](std::vector<std::string>& l) { l[0] = "7"; });
  EXPECT_NE(msg.find("expression-macros.dat:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("end of file"), std::string::npos) << msg;
}

TEST_F(WatersCopy, EmptyFileIsReported) {
  REQUIRE_WATERS();
  std::string msg = BreakAndImport("index.dat", [](std::vector<std::string>& l) { l.clear(); });
  EXPECT_NE(msg.find("index.dat:1:"), std::string::npos) << msg;
}

// Truncating any file anywhere must give an error that names that file (or, for a cut
// in trailing whitespace, a successful import) — never a crash or a hang.
TEST_F(WatersCopy, TruncatedAnywhereNeverCrashes) {
  REQUIRE_WATERS();
  for (const char* file : kFiles) {
    std::ifstream in(fs::path(MYOFACE_WATERS_DIR) / file, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (int step = 0; step < 25; ++step) {
      const size_t cut = text.size() * static_cast<size_t>(step) / 25;
      std::ofstream(dir_ / file, std::ios::binary | std::ios::trunc) << text.substr(0, cut);
      RigSource rig;
      Status st = ImportWaters(dir_.string(), &rig);
      if (!st.ok()) {
        EXPECT_NE(std::string(st.message()).find(file), std::string::npos)
            << "cut " << file << " at " << cut << ": " << st.message();
      }
    }
    std::ofstream(dir_ / file, std::ios::binary | std::ios::trunc) << text;
  }
}

}  // namespace
}  // namespace myoface::rigc
