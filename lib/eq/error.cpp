#include "eq/error.hpp"

namespace eq {

std::string quote(const std::string& name) {
  return "'" + name + "'";
}

}  // namespace eq
