#include "eq/action/invariant.hpp"

#include <cmath>

namespace eq::action {
namespace {

class Invariant : public FieldType {
 public:
  int components() const override { return 0; }
  Unit unit() const override { return Unit::none; }

  Json apply(const Json& value, const FrameMap&, const std::string&) const override {
    return value;
  }

  double distance(const Json& a, const Json& b, const std::string&) const override {
    if (a == b) {
      return 0.0;
    }
    if (a.is_number() && b.is_number()) {
      return std::abs(a.get<double>() - b.get<double>());
    }
    return 1.0;
  }

  void describe(Json&) const override {}
};

std::shared_ptr<const FieldType> parse_invariant(Attributes&) {
  return std::make_shared<Invariant>();
}

}  // namespace

FieldTypeInfo invariant_type() {
  return {"invariant",
          "a value the rotation does not change (a gripper, a relative yaw)",
          {},
          parse_invariant};
}

}  // namespace eq::action
