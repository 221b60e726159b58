// --expression / --contractions parsing shared by deform and render (contraction_args.h).
#include "contraction_args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace myoface::cli {
namespace {

std::string MuscleNames(const Rig& rig) {
  std::string s;
  for (int i = 0; i < rig.num_muscles(); ++i)
    s += (i ? ", " : "") + std::string(rig.muscle(i).name);
  return s;
}

std::string ExpressionNames(const Rig& rig) {
  std::string s;
  for (int e = 0; e < rig.num_expressions(); ++e)
    s += (e ? ", " : "") + std::string(rig.expression(e).name);
  return s.empty() ? "none" : s;
}

}  // namespace

bool PoseContractions(const Rig& rig, const std::string& expression, const std::string& spec,
                      std::vector<float>* c, std::string* error) {
  c->assign(static_cast<size_t>(rig.num_muscles()), 0.0f);
  if (!expression.empty()) {
    const int e = rig.FindExpression(expression.c_str());
    if (e < 0) {
      *error = "rig \"" + std::string(rig.name()) + "\" has no expression \"" + expression +
               "\" (--expression); its expressions: " + ExpressionNames(rig);
      return false;
    }
    const float* ec = rig.expression_contractions(e);
    c->assign(ec, ec + rig.num_muscles());
  }
  size_t pos = 0;
  while (pos <= spec.size()) {
    size_t comma = spec.find(',', pos);
    if (comma == std::string::npos) comma = spec.size();
    const std::string item = spec.substr(pos, comma - pos);
    pos = comma + 1;
    if (item.empty()) {
      if (comma == spec.size()) break;  // "" or a trailing comma
      *error = "empty item in --contractions \"" + spec + "\"";
      return false;
    }
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      *error = "expected name=value in --contractions, got \"" + item + "\"";
      return false;
    }
    const std::string name = item.substr(0, eq), value = item.substr(eq + 1);
    const int m = rig.FindMuscle(name.c_str());
    if (m < 0) {
      *error = "rig \"" + std::string(rig.name()) + "\" has no muscle \"" + name +
               "\" (--contractions); its muscles: " + MuscleNames(rig);
      return false;
    }
    char* end = nullptr;
    errno = 0;
    const float v = std::strtof(value.c_str(), &end);
    if (value.empty() || *end != '\0' || errno != 0 || !std::isfinite(v)) {
      *error = "bad contraction value \"" + value + "\" for " + name +
               " (--contractions: a finite number)";
      return false;
    }
    (*c)[static_cast<size_t>(m)] = v;
  }
  return true;
}

}  // namespace myoface::cli
