// `myoface cameras`: lists the cameras libcamera sees, with their ids (for --input
// camera:ID) and the viewfinder formats and sizes each offers.
#include <cstdio>

#include "command.h"
#include "myoface/platform/input/camera_source.h"

namespace {

void Setup(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand("cameras", "List cameras (libcamera) with ids, formats and sizes");
  cmd->callback([exit_code] {
    using namespace myoface;
    std::vector<platform::CameraInfo> cameras;
    const Status st = platform::ListCameras(&cameras);
    if (!st.ok()) {
      std::fprintf(stderr, "myoface cameras: %s\n", st.message());
      *exit_code = cli::kExitError;
      return;
    }
    if (cameras.empty()) {
      std::printf(
          "libcamera sees no cameras (check the cable or USB port, `cam -l`, and that "
          "this user may open /dev/video* and /dev/media*)\n");
    }
    for (const auto& c : cameras) {
      std::printf("camera:%d  id %s%s%s\n", c.index, c.id.c_str(),
                  c.model.empty() ? "" : "  model ", c.model.c_str());
      for (const auto& f : c.formats) {
        std::printf("    %-10s %s", f.pixel_format.c_str(), f.usable ? "" : "(not usable) ");
        for (size_t i = 0; i < f.sizes.size(); ++i)
          std::printf("%s%s", i ? " " : "", f.sizes[i].c_str());
        std::printf("\n");
      }
    }
    *exit_code = cli::kExitOk;
  });
}

}  // namespace

MYOFACE_COMMAND("cameras", Setup);
