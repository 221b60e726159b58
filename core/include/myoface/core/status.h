#pragma once
// Status: the error type used across myoface. No exceptions cross the public API; every
// fallible call returns a Status. The message lives in a fixed buffer so that reporting an
// error never allocates (errors can happen on the per-frame path, e.g. a NaN landmark).
#include <cstdarg>
#include <cstddef>
#include <cstdio>

namespace myoface {

/// What went wrong, coarse-grained; the message says the details (file, field, value).
enum class StatusCode : int {
  kOk = 0,
  kInvalidArgument,  ///< A caller-supplied value is out of range or malformed.
  kParseError,       ///< An input file or packet is malformed.
  kNotFound,         ///< A file, camera, name or face is absent.
  kOutOfMemory,      ///< A fixed capacity or arena is too small.
  kIoError,          ///< The OS refused a read/write/send.
  kUnavailable,      ///< A device is busy, gone, or a component is not built in.
  kCorrupt,          ///< A checksum or structural check failed.
  kInternal,         ///< A bug: an invariant did not hold.
};

/// Returns a short fixed name for a status code ("ok", "invalid argument", ...).
const char* StatusCodeName(StatusCode code);

/// A status code plus a human-readable message, by value, allocation-free.
/// [[nodiscard]]: a Status dropped on the floor is a compile error (-Werror), so every
/// failure is either handled or visibly ignored with a cast to void.
class [[nodiscard]] Status {
 public:
  static constexpr std::size_t kMaxMessage = 240;

  /// Success. Only the message's first byte is written: a success is constructed on
  /// every call of the frame path, and zeroing the whole buffer there is wasted work.
  Status() { message_[0] = '\0'; }
  /// Success, spelled out.
  static Status Ok() { return Status(); }
  /// An error with a printf-style message. The message is truncated to kMaxMessage-1 bytes.
  static Status Error(StatusCode code, const char* fmt, ...)
#if defined(__GNUC__)
      __attribute__((format(printf, 2, 3)))
#endif
      ;

  /// The one formatter behind every module's error helper (ErrorPrefix below): the
  /// message is "<prefix>: <fmt...>", or just the formatted text when prefix is null or
  /// empty; truncated to kMaxMessage-1 bytes.
  static Status ErrorV(StatusCode code, const char* prefix, const char* fmt, va_list ap);

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  /// The message; "" on success.
  const char* message() const { return message_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  char message_[kMaxMessage];  // NUL-terminated; bytes past the NUL are never read
};

/// A module's error helper, declared once per file with its code and message prefix:
///   constexpr ErrorPrefix Corrupt{StatusCode::kCorrupt, ".myo"};
///   return Corrupt("section %u is out of the blob", id);  // ".myo: section 3 is out ..."
/// The prefix may also be built at run time (a file name); it is read during the call.
struct ErrorPrefix {
  StatusCode code;
  const char* prefix;
  Status operator()(const char* fmt, ...) const
#if defined(__GNUC__)
      __attribute__((format(printf, 2, 3)))
#endif
      ;
};

}  // namespace myoface

/// Propagate an error Status to the caller.
#define MYOFACE_RETURN_IF_ERROR(expr) \
  do {                                \
    ::myoface::Status _st = (expr);   \
    if (!_st.ok()) return _st;        \
  } while (0)
