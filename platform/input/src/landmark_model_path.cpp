// DefaultLandmarkModel(): see dlib_landmark_detector.h.
#include <sys/stat.h>

#include "myoface/platform/input/dlib_landmark_detector.h"

namespace myoface::platform {

std::string DefaultLandmarkModel() {
  struct stat st {};
  if (::stat(MYOFACE_INSTALLED_LANDMARK_MODEL, &st) == 0 && S_ISREG(st.st_mode)) {
    return MYOFACE_INSTALLED_LANDMARK_MODEL;
  }
  return kDebianDlibLandmarkModel;
}

}  // namespace myoface::platform
