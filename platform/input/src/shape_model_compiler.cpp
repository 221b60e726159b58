// CompileShapeModel: dlib .dat -> .myl. See shape_model_compiler.h and shape_model_format.h.
#include "myoface/platform/input/shape_model_compiler.h"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>

#include <dlib/image_processing.h>
#include <dlib/serialize.h>

#include "myoface/platform/input/shape_model.h"
#include "shape_model_format.h"

namespace myoface::platform {
namespace {

// dlib's shape_predictor serialisation (version 1): these five members, in this order.
struct DlibCascade {
  dlib::matrix<float, 0, 1> initial_shape;
  std::vector<std::vector<dlib::impl::regression_tree>> forests;
  std::vector<std::vector<unsigned long>> anchor_idx;
  std::vector<std::vector<dlib::vector<float, 2>>> deltas;
};

Status Unfit(const std::string& path, const char* fmt, ...) __attribute__((format(printf, 2, 3)));
Status Unfit(const std::string& path, const char* fmt, ...) {
  const std::string prefix = "dlib shape predictor " + path;
  va_list ap;
  va_start(ap, fmt);
  Status s = Status::ErrorV(StatusCode::kCorrupt, prefix.c_str(), fmt, ap);
  va_end(ap);
  return s;
}

Status ReadDlib(const std::string& path, DlibCascade* c) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return Status::Error(StatusCode::kNotFound, "dlib shape predictor %s: cannot open",
                         path.c_str());
  try {
    int version = 0;
    dlib::deserialize(version, in);
    if (version != 1) return Unfit(path, "serialisation version %d, dlib writes 1", version);
    dlib::deserialize(c->initial_shape, in);
    dlib::deserialize(c->forests, in);
    dlib::deserialize(c->anchor_idx, in);
    dlib::deserialize(c->deltas, in);
  } catch (const std::exception& e) {
    return Unfit(path, "cannot be read: %s", e.what());
  }
  return Status::Ok();
}

// The format's regularity (equal trees, depths and feature counts): what dlib's trainer
// always produces; anything else is refused with what differs.
Status CheckShape(const std::string& path, const DlibCascade& c, myl::Header* h) {
  const long n2 = c.initial_shape.size();
  if (n2 < 4 || n2 % 2 != 0 || n2 / 2 > static_cast<long>(myl::kMaxPoints))
    return Unfit(path, "initial shape of %ld values", n2);
  const size_t levels = c.forests.size();
  if (levels == 0 || levels > myl::kMaxLevels || c.anchor_idx.size() != levels ||
      c.deltas.size() != levels)
    return Unfit(path, "%zu/%zu/%zu cascade levels (forests/anchors/deltas)", levels,
                 c.anchor_idx.size(), c.deltas.size());
  const size_t trees = c.forests[0].size();
  if (trees == 0 || trees > myl::kMaxTreesPerLevel)
    return Unfit(path, "level 0 has %zu trees", trees);
  const size_t nodes = c.forests[0][0].splits.size();
  int depth = 0;
  while ((size_t{1} << depth) - 1 < nodes) ++depth;
  if (depth == 0 || depth > static_cast<int>(myl::kMaxTreeDepth) ||
      (size_t{1} << depth) - 1 != nodes)
    return Unfit(path, "a tree of %zu splits is not complete", nodes);
  const size_t features = c.deltas[0].size();
  if (features < 2 || features > myl::kMaxFeaturesPerLevel)
    return Unfit(path, "%zu feature pixels", features);
  for (size_t l = 0; l < levels; ++l) {
    if (c.forests[l].size() != trees)
      return Unfit(path,
                   "level %zu has %zu trees, level 0 %zu (the .myl format needs equal levels)", l,
                   c.forests[l].size(), trees);
    if (c.deltas[l].size() != features || c.anchor_idx[l].size() != features)
      return Unfit(path, "level %zu has %zu/%zu feature pixels, level 0 %zu", l, c.deltas[l].size(),
                   c.anchor_idx[l].size(), features);
    for (unsigned long a : c.anchor_idx[l])
      if (a >= static_cast<unsigned long>(n2 / 2))
        return Unfit(path, "level %zu: anchor %lu out of range", l, a);
    for (size_t t = 0; t < trees; ++t) {
      const auto& tree = c.forests[l][t];
      if (tree.splits.size() != nodes || tree.leaf_values.size() != nodes + 1)
        return Unfit(path, "level %zu tree %zu: %zu splits and %zu leaves, expected %zu and %zu", l,
                     t, tree.splits.size(), tree.leaf_values.size(), nodes, nodes + 1);
      for (const auto& s : tree.splits)
        if (s.idx1 >= features || s.idx2 >= features || !std::isfinite(s.thresh))
          return Unfit(
              path, "level %zu tree %zu: split feature out of range or threshold not finite", l, t);
      for (const auto& leaf : tree.leaf_values)
        if (leaf.size() != n2)
          return Unfit(path, "level %zu tree %zu: leaf of %ld values", l, t, leaf.size());
    }
  }
  std::memset(h, 0, sizeof *h);
  std::memcpy(h->magic, myl::kMagic, 4);
  h->version = myl::kVersion;
  h->header_bytes = myl::kHeaderBytes;
  h->section_count = myl::kNumSections;
  h->num_points = static_cast<uint32_t>(n2 / 2);
  h->num_levels = static_cast<uint32_t>(levels);
  h->trees_per_level = static_cast<uint32_t>(trees);
  h->tree_depth = static_cast<uint32_t>(depth);
  h->features_per_level = static_cast<uint32_t>(features);
  return Status::Ok();
}

// Appends `bytes` at the next 16-byte boundary and records the section.
void AddSection(std::vector<uint8_t>* out, myl::SectionEntry* e, uint32_t id, const void* data,
                size_t bytes, uint32_t count) {
  out->resize((out->size() + myl::kSectionAlign - 1) / myl::kSectionAlign * myl::kSectionAlign, 0);
  e->id = id;
  e->offset = static_cast<uint32_t>(out->size());
  e->size = static_cast<uint32_t>(bytes);
  e->count = count;
  const auto* p = static_cast<const uint8_t*>(data);
  out->insert(out->end(), p, p + bytes);
}

template <typename Q>
void QuantiseLeaves(const DlibCascade& c, int qmax, std::vector<float>* scales, std::vector<Q>* q,
                    ShapeModelCompileReport* report) {
  double sum_err = 0;
  size_t n = 0;
  for (const auto& level : c.forests) {
    for (const auto& tree : level) {
      float peak = 0;
      for (const auto& leaf : tree.leaf_values)
        for (long k = 0; k < leaf.size(); ++k) peak = std::max(peak, std::fabs(leaf(k)));
      // The scale maps the tree's largest magnitude onto qmax: rounding to nearest then
      // errs by at most half a step, scale / 2, on every value.
      const float scale = peak > 0 ? peak / static_cast<float>(qmax) : 0.0f;
      scales->push_back(scale);
      for (const auto& leaf : tree.leaf_values) {
        for (long k = 0; k < leaf.size(); ++k) {
          long v = scale > 0 ? std::lround(leaf(k) / scale) : 0;
          v = std::min<long>(qmax, std::max<long>(-qmax, v));
          q->push_back(static_cast<Q>(v));
          const double err = std::fabs(static_cast<double>(scale) * v - leaf(k));
          report->max_leaf_error = std::max(report->max_leaf_error, err);
          sum_err += err;
          ++n;
        }
      }
    }
  }
  report->mean_leaf_error = n ? sum_err / static_cast<double>(n) : 0;
}

}  // namespace

Status CompileShapeModel(const std::string& dat_path, const ShapeModelCompileOptions& options,
                         std::vector<uint8_t>* out, ShapeModelCompileReport* report) {
  out->clear();
  *report = ShapeModelCompileReport{};
  if (options.leaf_bits != 8 && options.leaf_bits != 16)
    return Status::Error(StatusCode::kInvalidArgument, "compile-landmarks: leaf bits %d (8 or 16)",
                         options.leaf_bits);
  DlibCascade c;
  MYOFACE_RETURN_IF_ERROR(ReadDlib(dat_path, &c));
  myl::Header h;
  MYOFACE_RETURN_IF_ERROR(CheckShape(dat_path, c, &h));
  h.leaf_encoding = options.leaf_bits == 8 ? myl::kLeafInt8 : myl::kLeafInt16;

  std::vector<float> mean(c.initial_shape.begin(), c.initial_shape.end());
  std::vector<uint16_t> anchors;
  std::vector<float> deltas;
  for (size_t l = 0; l < c.deltas.size(); ++l) {
    for (size_t k = 0; k < c.deltas[l].size(); ++k) {
      anchors.push_back(static_cast<uint16_t>(c.anchor_idx[l][k]));
      deltas.push_back(c.deltas[l][k].x());
      deltas.push_back(c.deltas[l][k].y());
    }
  }
  std::vector<myl::Split> splits;
  for (const auto& level : c.forests) {
    for (const auto& tree : level) {
      for (const auto& s : tree.splits) {
        // Differences of 8-bit pixels lie in -255..255: d > t <=> d > floor(t), and a
        // threshold beyond that range is the same as its nearest end.
        double t = std::floor(static_cast<double>(s.thresh));
        if (t < -256 || t > 255) ++report->clamped_thresholds;
        t = std::min(255.0, std::max(-256.0, t));
        splits.push_back(myl::Split{static_cast<uint16_t>(s.idx1), static_cast<uint16_t>(s.idx2),
                                    static_cast<int16_t>(t), 0});
      }
    }
  }
  std::vector<float> scales;
  std::vector<int8_t> q8;
  std::vector<int16_t> q16;
  if (options.leaf_bits == 8) {
    QuantiseLeaves(c, 127, &scales, &q8, report);
  } else {
    QuantiseLeaves(c, 32767, &scales, &q16, report);
  }

  out->assign(myl::kHeaderBytes + myl::kNumSections * myl::kSectionEntryBytes, 0);
  myl::SectionEntry e[myl::kNumSections];
  AddSection(out, &e[0], myl::kMeanShape, mean.data(), mean.size() * sizeof(float),
             static_cast<uint32_t>(mean.size()));
  AddSection(out, &e[1], myl::kAnchors, anchors.data(), anchors.size() * sizeof(uint16_t),
             static_cast<uint32_t>(anchors.size()));
  AddSection(out, &e[2], myl::kDeltas, deltas.data(), deltas.size() * sizeof(float),
             static_cast<uint32_t>(deltas.size()));
  AddSection(out, &e[3], myl::kSplits, splits.data(), splits.size() * sizeof(myl::Split),
             static_cast<uint32_t>(splits.size()));
  AddSection(out, &e[4], myl::kLeafScales, scales.data(), scales.size() * sizeof(float),
             static_cast<uint32_t>(scales.size()));
  if (options.leaf_bits == 8) {
    AddSection(out, &e[5], myl::kLeaves, q8.data(), q8.size(), static_cast<uint32_t>(q8.size()));
  } else {
    AddSection(out, &e[5], myl::kLeaves, q16.data(), q16.size() * sizeof(int16_t),
               static_cast<uint32_t>(q16.size()));
  }
  h.total_size = static_cast<uint32_t>(out->size());
  std::memcpy(out->data() + myl::kHeaderBytes, e, sizeof e);
  std::memcpy(out->data(), &h, sizeof h);
  h.crc32 = static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), out->data() + myl::kCrcStart,
                                        static_cast<uInt>(out->size() - myl::kCrcStart)));
  std::memcpy(out->data(), &h, sizeof h);

  // Check what was produced with the board's loader, so a compiler bug shows up here (on
  // a 16-byte aligned copy, as the loader reads it from its arena).
  struct alignas(16) Block {
    unsigned char b[16];
  };
  std::vector<Block> copy((out->size() + 15) / 16);
  std::memcpy(copy.data(), out->data(), out->size());
  ShapeModel model;
  Status st = BindShapeModel(copy.data(), out->size(), &model);
  if (!st.ok())
    return Status::Error(st.code(), "compile-landmarks produced a model its loader refuses: %s",
                         st.message());
  report->points = model.num_points;
  report->levels = model.num_levels;
  report->trees_per_level = model.trees_per_level;
  report->tree_depth = model.tree_depth;
  report->features_per_level = model.features_per_level;
  report->bytes = out->size();
  return Status::Ok();
}

Status WriteShapeModelFile(const std::string& path, const std::vector<uint8_t>& bytes) {
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(tmp.c_str(), "wb"), &std::fclose);
  if (!f) return Status::Error(StatusCode::kIoError, "%s: cannot open for writing", tmp.c_str());
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f.get()) == bytes.size();
  ok = std::fflush(f.get()) == 0 && ok;
  ok = ::fsync(::fileno(f.get())) == 0 && ok;
  ok = std::fclose(f.release()) == 0 && ok;
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return Status::Error(StatusCode::kIoError, "%s: write failed", path.c_str());
  }
  return Status::Ok();
}

}  // namespace myoface::platform
