// Support-mode names, for command lines and reports.
#include <string>

#include "gait/dynamics/contact.hpp"

namespace gait::dynamics {

const char* supportName(Support support) {
  switch (support) {
    case Support::kRight: return "right";
    case Support::kLeft: return "left";
    case Support::kDouble: return "double";
  }
  return "?";
}

Support parseSupport(const std::string& text) {
  for (Support s : {Support::kRight, Support::kLeft, Support::kDouble})
    if (text == supportName(s)) return s;
  throw std::invalid_argument("unknown support mode '" + text + "' (expected right, left or double)");
}

}  // namespace gait::dynamics
