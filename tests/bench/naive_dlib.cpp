// bench_naive_dlib: the baseline of issue 9 -- the pipeline a user writes with dlib alone:
// on every frame, run the HOG frontal face detector on the whole image and predict the 68
// landmarks in the best box. No tracking, no downscaling (the clip is 640x480, which our
// detector also detects at, see DlibDetectorOptions::detect_max_width). Frames come from
// the same Y4M reader as the run loop's. Prints frames, faces and the process CPU time of
// the loop, so tools/bench.sh can compare CPU time per clip with the run loop's.
//   bench_naive_dlib CLIP.y4m [MODEL.dat]
#include <time.h>

#include <cstdio>
#include <string>

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>

#include "myoface/platform/input/frame_source_factory.h"

namespace {
double CpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_naive_dlib CLIP.y4m [MODEL.dat]\n");
    return 2;
  }
  std::string model = argc > 2 ? argv[2] : "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
  myoface::platform::FrameSourceOptions fo;
  auto source = myoface::platform::MakeFrameSource(argv[1], fo);
  if (!source || !source->Open().ok()) {
    std::fprintf(stderr, "bench_naive_dlib: cannot open %s\n", argv[1]);
    return 1;
  }
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  dlib::shape_predictor predictor;
  dlib::deserialize(model) >> predictor;
  dlib::array2d<unsigned char> img;
  long frames = 0, faces = 0;
  double checksum = 0;
  double c0 = CpuSeconds();
  for (;;) {
    myoface::GrayView v;
    myoface::Status why;
    myoface::FrameResult r = source->Next(&v, &why);
    if (r == myoface::FrameResult::kEnd || r == myoface::FrameResult::kFatal) break;
    if (r != myoface::FrameResult::kFrame) continue;
    ++frames;
    img.set_size(v.height, v.width);
    for (int y = 0; y < v.height; ++y)
      for (int x = 0; x < v.width; ++x) img[y][x] = v.data[y * v.stride_bytes + x];
    std::vector<dlib::rectangle> boxes = detector(img);
    if (boxes.empty()) continue;
    ++faces;
    dlib::full_object_detection shape = predictor(img, boxes[0]);
    checksum += shape.part(30).x();  // keep the prediction observable
  }
  double cpu = CpuSeconds() - c0;
  std::printf(
      "naive: %ld frames, face found on %ld, loop cpu %.3f s (%.1f fps cpu), checksum %.0f\n",
      frames, faces, cpu, frames / (cpu > 0 ? cpu : 1e-9), checksum);
  return 0;
}
