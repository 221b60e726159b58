#include "myoface/runtime/rig.h"

#include <cassert>
#include <cstring>

namespace myoface {

int Rig::FindMuscle(const char* name) const {
  for (int i = 0; i < num_muscles_; ++i)
    if (std::strcmp(muscles_[i].name, name) == 0) return i;
  return -1;
}

int Rig::FindFeaturePoint(const char* name) const {
  for (int i = 0; i < num_feature_points_; ++i)
    if (std::strcmp(feature_points_[i].name, name) == 0) return i;
  return -1;
}

int Rig::FindExpression(const char* name) const {
  for (int i = 0; i < num_expressions_; ++i)
    if (std::strcmp(expressions_[i].name, name) == 0) return i;
  return -1;
}

const InfluenceEntry* Rig::influence(int i, uint32_t* count) const {
  assert(i >= 0 && i < num_muscles_);
  const RigMuscle& m = muscles_[i];
  if (m.params.kind == MuscleKind::kRotation) {
    *count = 0;
    return influence_;
  }
  *count = m.table_count;
  return influence_ + m.table_begin;
}

const VertexWeight* Rig::rotation_weights(int i, uint32_t* count) const {
  assert(i >= 0 && i < num_muscles_);
  const RigMuscle& m = muscles_[i];
  if (m.params.kind != MuscleKind::kRotation) {
    *count = 0;
    return rotation_;
  }
  *count = m.table_count;
  return rotation_ + m.table_begin;
}

const VertexWeight* Rig::group_weights(int i, uint32_t* count) const {
  assert(i >= 0 && i < num_muscles_);
  *count = muscles_[i].group_count;
  return group_ + muscles_[i].group_begin;
}

}  // namespace myoface
