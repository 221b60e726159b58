// Waters conformance: the imported Parke–Waters rig, compiled to .myo and loaded, has the
// influence tables of golden/influence-geoface.csv, and both deformation modes reproduce
// golden/expressions.csv for all 6 expressions (<= 1e-4). The golden files were computed
// independently in double precision; vertices are matched by their neutral position
// rounded to 4 decimals. Skips (with a message) only when MYOFACE_WATERS_DIR is absent.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "myoface/rigc/rig_file.h"
#include "myoface/rigc/waters_import.h"
#include "myoface/runtime/deformer.h"
#include "myoface/runtime/rig_compiler.h"

namespace myoface::rigc {
namespace {

namespace fs = std::filesystem;
constexpr double kTolerance = 1e-4;

const fs::path kWaters(MYOFACE_WATERS_DIR);

bool HaveGolden() {
  for (const char* f : {"faceline.dat", "index.dat", "muscle.dat", "expression-macros.dat",
                        "golden/influence-geoface.csv", "golden/expressions.csv"})
    if (!fs::exists(kWaters / f)) return false;
  return true;
}

#define REQUIRE_GOLDEN()                                                                        \
  if (!HaveGolden())                                                                            \
  GTEST_SKIP() << "Parke-Waters reference data (with golden/) not found in " MYOFACE_WATERS_DIR \
                  " (configure with -DMYOFACE_WATERS_DIR=...)"

// "x,y,z" with 4 decimals, -0.0000 written as 0.0000, as the golden files identify vertices.
std::string PositionKey(double x, double y, double z) {
  char buf[96];
  auto fix = [](double v) { return std::fabs(v) < 0.00005 ? 0.0 : v; };
  std::snprintf(buf, sizeof(buf), "%.4f,%.4f,%.4f", fix(x), fix(y), fix(z));
  return buf;
}

struct CsvRow {
  std::string name;
  std::vector<double> values;
};

std::vector<CsvRow> ReadCsv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);  // header
  std::vector<CsvRow> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    CsvRow row;
    std::getline(ss, row.name, ',');
    std::string cell;
    while (std::getline(ss, cell, ',')) row.values.push_back(std::stod(cell));
    rows.push_back(std::move(row));
  }
  return rows;
}

class WatersConformance : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!HaveGolden()) return;
    RigSource source;
    Status st = ImportWaters(kWaters.string(), &source);
    ASSERT_TRUE(st.ok()) << st.message();
    std::vector<uint8_t> blob;
    st = CompileRig(source, &blob);
    ASSERT_TRUE(st.ok()) << st.message();
    st = LoadRigBlob(std::move(blob), "waters.myo", &loaded_);
    ASSERT_TRUE(st.ok()) << st.message();
    const Rig& rig = *loaded_.rig();
    for (uint32_t v = 0; v < rig.num_vertices(); ++v) {
      const float* p = rig.neutral_xyz() + 3 * v;
      vertex_of_[PositionKey(p[0], p[1], p[2])] = v;
    }
    ASSERT_EQ(vertex_of_.size(), rig.num_vertices()) << "rounded positions are unique";
  }

  // Vertex index of a golden row (x0, y0, z0 in values[0..2]), or -1.
  int VertexOf(const CsvRow& row) const {
    auto it = vertex_of_.find(PositionKey(row.values[0], row.values[1], row.values[2]));
    return it == vertex_of_.end() ? -1 : static_cast<int>(it->second);
  }

  // Poses expression `e` in `mode`.
  std::vector<float> Pose(int e, DeformMode mode) {
    const Rig& rig = *loaded_.rig();
    std::vector<unsigned char> scratch(Deformer::ArenaBytes(rig));
    Arena arena(scratch.data(), scratch.size());
    Deformer deformer;
    EXPECT_TRUE(deformer.Init(rig, &arena).ok());
    deformer.set_mode(mode);
    std::vector<float> xyz(3 * rig.num_vertices());
    Status st = deformer.Deform(rig.expression_contractions(e), xyz.data());
    EXPECT_TRUE(st.ok()) << st.message();
    return xyz;
  }

  LoadedRig loaded_;
  std::map<std::string, uint32_t> vertex_of_;
};

TEST_F(WatersConformance, InfluenceTablesMatchGolden) {
  REQUIRE_GOLDEN();
  const Rig& rig = *loaded_.rig();
  const auto rows = ReadCsv(kWaters / "golden/influence-geoface.csv");
  ASSERT_FALSE(rows.empty());
  // Golden displacement per (muscle, vertex).
  std::map<std::pair<int, int>, std::array<double, 3>> golden;
  for (const auto& row : rows) {
    ASSERT_EQ(row.values.size(), 6u) << row.name;
    const int m = rig.FindMuscle(row.name.c_str());
    ASSERT_GE(m, 0) << "golden muscle " << row.name << " missing from the import";
    const int v = VertexOf(row);
    ASSERT_GE(v, 0) << "golden vertex " << PositionKey(row.values[0], row.values[1], row.values[2]);
    golden[{m, v}] = {row.values[3], row.values[4], row.values[5]};
  }
  double worst = 0;
  size_t compared = 0;
  for (int m = 0; m < rig.num_muscles(); ++m) {
    uint32_t n = 0;
    const InfluenceEntry* e = rig.influence(m, &n);
    std::map<int, const InfluenceEntry*> table;
    for (uint32_t k = 0; k < n; ++k) table[static_cast<int>(e[k].vertex)] = &e[k];
    // Every golden entry is in the table with the same displacement...
    for (const auto& [key, d] : golden) {
      if (key.first != m) continue;
      auto it = table.find(key.second);
      double got[3] = {0, 0, 0};
      if (it != table.end())
        for (int a = 0; a < 3; ++a) got[a] = it->second->d[a];
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(got[a], d[a], kTolerance)
            << rig.muscle(m).name << " vertex " << key.second << " axis " << a;
        worst = std::max(worst, std::fabs(got[a] - d[a]));
      }
      ++compared;
    }
    // ...and the table moves no vertex the golden file leaves still.
    for (const auto& [v, entry] : table) {
      if (golden.count({m, v})) continue;
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(entry->d[a], 0.0, kTolerance)
            << rig.muscle(m).name << " moves vertex " << v << " which golden leaves still";
    }
  }
  EXPECT_EQ(compared, rows.size());
  std::printf("influence tables: %zu golden entries, max |difference| %.3g\n", compared, worst);
}

// Max |linear - sequential| per expression, from our own poses (for docs/deformation.md).
TEST_F(WatersConformance, ExpressionsMatchGoldenInBothModes) {
  REQUIRE_GOLDEN();
  const Rig& rig = *loaded_.rig();
  const auto rows = ReadCsv(kWaters / "golden/expressions.csv");
  ASSERT_EQ(rows.size(), 6u * rig.num_vertices());
  std::map<std::string, std::vector<const CsvRow*>> by_expression;
  for (const auto& row : rows) {
    ASSERT_EQ(row.values.size(), 9u);
    by_expression[row.name].push_back(&row);
  }
  ASSERT_EQ(by_expression.size(), 6u);
  for (const auto& [name, list] : by_expression) {
    const int e = rig.FindExpression(name.c_str());
    ASSERT_GE(e, 0) << name;
    const std::vector<float> linear = Pose(e, DeformMode::kTables);
    const std::vector<float> sequential = Pose(e, DeformMode::kSequential);
    double worst_linear = 0, worst_sequential = 0, mode_gap = 0, largest_move = 0;
    for (const CsvRow* row : list) {
      const int v = VertexOf(*row);
      ASSERT_GE(v, 0) << name;
      for (int a = 0; a < 3; ++a) {
        const double l = linear[3 * v + a], s = sequential[3 * v + a];
        EXPECT_NEAR(l, row->values[3 + a], kTolerance) << name << " linear, vertex " << v;
        EXPECT_NEAR(s, row->values[6 + a], kTolerance) << name << " sequential, vertex " << v;
        worst_linear = std::max(worst_linear, std::fabs(l - row->values[3 + a]));
        worst_sequential = std::max(worst_sequential, std::fabs(s - row->values[6 + a]));
      }
      const float* x0 = rig.neutral_xyz() + 3 * v;
      double gap2 = 0, move2 = 0;
      for (int a = 0; a < 3; ++a) {
        gap2 += std::pow(linear[3 * v + a] - sequential[3 * v + a], 2);
        move2 += std::pow(linear[3 * v + a] - x0[a], 2);
      }
      mode_gap = std::max(mode_gap, std::sqrt(gap2));
      largest_move = std::max(largest_move, std::sqrt(move2));
    }
    std::printf(
        "%-9s vs golden: linear %.2e, sequential %.2e | max |linear - sequential| "
        "%.4f, max linear displacement %.4f\n",
        name.c_str(), worst_linear, worst_sequential, mode_gap, largest_move);
  }
}

}  // namespace
}  // namespace myoface::rigc
