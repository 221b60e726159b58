#pragma once
// Reading and writing the rig source form (JSON + optional OBJ mesh), see
// docs/model-format.md. Host side only: these use std::string/std::vector freely.
#include <string>
#include <vector>

#include "myoface/core/status.h"
#include "myoface/runtime/rig_source.h"

namespace myoface::rigc {

/// Reads a rig JSON file into `out` (replacing its contents) and validates it with the
/// runtime's ValidateRigSource(). A mesh given as {"obj": path} is read relative to the
/// JSON file's folder. Every error names the file, the JSON pointer of the offending
/// field (e.g. "/muscles/2/zone_deg") and the value found. If `files_read` is given, the
/// paths of the JSON and OBJ files read are appended to it (for build dependency files).
Status LoadRigJson(const std::string& path, RigSource* out,
                   std::vector<std::string>* files_read = nullptr);

/// Same as LoadRigJson, from JSON text already in memory. `origin` names the text in
/// messages and is the base for a relative {"obj": path} (its folder).
Status ParseRigJson(const std::string& text, const std::string& origin, RigSource* out,
                    std::vector<std::string>* files_read = nullptr);

/// How WriteRigJson stores the mesh.
struct RigJsonMesh {
  /// Empty: vertices and triangles inline in the JSON. Otherwise the OBJ file to write;
  /// the JSON refers to it relative to the JSON file's folder when it lies below it.
  std::string obj_path;
};

/// Writes `rig` as a version-1 rig JSON file that LoadRigJson reads back to an equal
/// RigSource (floats are printed in their shortest exact form).
Status WriteRigJson(const RigSource& rig, const std::string& json_path,
                    const RigJsonMesh& mesh = {});

}  // namespace myoface::rigc
