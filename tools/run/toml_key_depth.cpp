#include "toml_key_depth.h"

namespace myoface::run {

Status CheckTomlKeyDepth(const std::string& text, const std::string& path) {
  // Dots outside strings and comments are counted from the start of a key (line start,
  // '[' of a header, '{' or ',' of an inline table) to the next of those or '=' / ']'.
  // A value holds at most one dot between delimiters ("1.5", a time's fraction), so only
  // a key can reach the limit.
  int line = 1, dots = 0;
  std::size_t i = 0;
  const std::size_t n = text.size();
  auto starts = [&](const char* s) { return text.compare(i, 3, s) == 0; };
  while (i < n) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      dots = 0;
      ++i;
    } else if (c == '#') {
      while (i < n && text[i] != '\n') ++i;
    } else if (starts("\"\"\"") || starts("'''")) {
      const std::string close = text.substr(i, 3);
      i += 3;
      while (i < n && text.compare(i, 3, close) != 0) {
        if (text[i] == '\n') ++line;
        if (close[0] == '"' && text[i] == '\\') ++i;
        ++i;
      }
      i += 3;
    } else if (c == '"' || c == '\'') {
      ++i;
      while (i < n && text[i] != c && text[i] != '\n') {
        if (c == '"' && text[i] == '\\') ++i;
        ++i;
      }
      ++i;
    } else {
      if (c == '.') {
        if (++dots >= kMaxTomlKeyComponents) {
          return Status::Error(StatusCode::kParseError,
                               "%s:%d: a key with more than %d dotted components", path.c_str(),
                               line, kMaxTomlKeyComponents);
        }
      } else if (c == '=' || c == '[' || c == ']' || c == '{' || c == ',') {
        dots = 0;
      }
      ++i;
    }
  }
  return Status::Ok();
}

}  // namespace myoface::run
