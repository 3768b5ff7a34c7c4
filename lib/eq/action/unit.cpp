#include "eq/action/unit.hpp"

namespace eq::action {

std::string unit_symbol(Unit unit) {
  switch (unit) {
    case Unit::pixel:
      return "px";
    case Unit::radian:
      return "rad";
    case Unit::degree:
      return "deg";
    case Unit::world:
      return "world";
    case Unit::map:
      return "map";
    case Unit::none:
      break;
  }
  return "";
}

}  // namespace eq::action
