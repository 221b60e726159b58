#include "jpeg_gray_encoder.h"

#include <csetjmp>
#include <cstdio>  // jpeglib.h needs FILE and size_t declared first

#include <jpeglib.h>

namespace myoface::http {
namespace {

// libjpeg's default error handler calls exit(); ours jumps back to Encode().
struct ErrorManager {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
};
void ErrorExit(j_common_ptr cinfo) {
  std::longjmp(reinterpret_cast<ErrorManager*>(cinfo->err)->jump, 1);
}
void SilentMessage(j_common_ptr) {}

// A destination over our fixed buffer: no realloc (jpeg_mem_dest would), an overflow is
// an error of this frame, not a crash.
struct FixedDestination {
  jpeg_destination_mgr mgr;
  JOCTET* begin = nullptr;
  std::size_t capacity = 0;
  bool overflow = false;
  JOCTET scratch[256];
};
void InitDestination(j_compress_ptr cinfo) {
  auto* d = reinterpret_cast<FixedDestination*>(cinfo->dest);
  d->mgr.next_output_byte = d->begin;
  d->mgr.free_in_buffer = d->capacity;
}
boolean EmptyOutputBuffer(j_compress_ptr cinfo) {
  auto* d = reinterpret_cast<FixedDestination*>(cinfo->dest);
  d->overflow = true;  // keep libjpeg going into a scratch area; the result is discarded
  d->mgr.next_output_byte = d->scratch;
  d->mgr.free_in_buffer = sizeof(d->scratch);
  return TRUE;
}
void TermDestination(j_compress_ptr) {}

}  // namespace

void JpegGrayEncoder::Init(int max_width, int max_height, int quality) {
  // A baseline grayscale JPEG at quality <= 95 stays well under one byte per pixel; the
  // 2x + 4 KiB margin makes an overflow a sign of a bug, and it is caught anyway.
  out_.assign(kHeadroom + static_cast<std::size_t>(max_width) * max_height * 2 + 4096, 0);
  quality_ = quality;
}

std::size_t JpegGrayEncoder::Encode(const uint8_t* pixels, int width, int height, int stride) {
  jpeg_compress_struct cinfo;
  ErrorManager err;
  FixedDestination dest;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = ErrorExit;
  err.mgr.output_message = SilentMessage;
  if (setjmp(err.jump)) {
    jpeg_destroy_compress(&cinfo);
    return 0;
  }
  jpeg_create_compress(&cinfo);
  dest.begin = out_.data() + kHeadroom;
  dest.capacity = out_.size() - kHeadroom;
  dest.mgr.init_destination = InitDestination;
  dest.mgr.empty_output_buffer = EmptyOutputBuffer;
  dest.mgr.term_destination = TermDestination;
  cinfo.dest = &dest.mgr;
  cinfo.image_width = static_cast<JDIMENSION>(width);
  cinfo.image_height = static_cast<JDIMENSION>(height);
  cinfo.input_components = 1;
  cinfo.in_color_space = JCS_GRAYSCALE;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, quality_, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row =
        const_cast<JSAMPROW>(pixels + static_cast<std::size_t>(cinfo.next_scanline) * stride);
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  const std::size_t size = dest.capacity - dest.mgr.free_in_buffer;
  const bool overflow = dest.overflow;
  jpeg_destroy_compress(&cinfo);
  return overflow ? 0 : size;
}

}  // namespace myoface::http
