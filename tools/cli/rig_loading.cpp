// `--rig FILE` handling shared by the subcommands (see rig_loading.h).
#include "rig_loading.h"

#include <string>
#include <vector>

#include "myoface/runtime/default_rig.h"

namespace myoface::cli {

CLI::Option* AddRigOption(CLI::App* cmd, std::string* path) {
  return cmd
      ->add_option("--rig", *path,
                   "Rig file: rig JSON (compiled in memory) or compiled .myo. Default: the "
                   "built-in rig (" +
                       std::string(DefaultRigSourceName()) + ")")
      ->type_name("FILE");
}

Status LoadCommandRig(const std::string& path, rigc::LoadedRig* out) {
  if (!path.empty()) return rigc::LoadRigFile(path, out);
  size_t size = 0;
  const uint8_t* blob = DefaultRigBlob(&size);
  return rigc::LoadRigBlob(std::vector<uint8_t>(blob, blob + size),
                           std::string("built-in default rig (") + DefaultRigSourceName() + ")",
                           out);
}

}  // namespace myoface::cli
