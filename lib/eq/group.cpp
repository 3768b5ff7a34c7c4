#include "eq/group.hpp"

#include <cmath>
#include <numbers>

#include "eq/error.hpp"

namespace eq {

Group Group::parse(const std::string& name) {
  const std::string hint =
      " (expected C<N> or D<N>, N from 1 to " + std::to_string(kMaxRotations) + ", e.g. C4 or D4)";
  if (name.size() < 2 || name.size() > 5)
    throw UsageError("unknown group " + quote(name) + hint);
  const char kind = name[0];
  if (kind != 'C' && kind != 'c' && kind != 'D' && kind != 'd') {
    throw UsageError("unknown group " + quote(name) + hint);
  }
  int n = 0;
  for (std::size_t i = 1; i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9' || (i == 1 && name[i] == '0')) {
      throw UsageError("unknown group " + quote(name) + hint);
    }
    n = n * 10 + (name[i] - '0');
  }
  if (n < 1 || n > kMaxRotations)
    throw UsageError("unknown group " + quote(name) + hint);
  return Group(kind == 'D' || kind == 'd', n);
}

Group::Group(bool dihedral, int rotations) : m_dihedral(dihedral), m_rotations(rotations) {
  if (rotations < 1 || rotations > kMaxRotations) {
    throw UsageError("a group needs 1 to " + std::to_string(kMaxRotations) + " rotations, not " +
                     std::to_string(rotations));
  }
}

std::string Group::name() const {
  return (m_dihedral ? "D" : "C") + std::to_string(m_rotations);
}

void Group::check_index(int index) const {
  if (index < 0 || index >= order()) {
    throw Error("element " + std::to_string(index) + " is not in " + name() + " (indices 0 to " +
                std::to_string(order() - 1) + ")");
  }
}

GroupElement Group::element(int index) const {
  check_index(index);
  return index < m_rotations ? GroupElement{index, false} : GroupElement{index - m_rotations, true};
}

int Group::index(GroupElement e) const {
  if (e.rotation < 0 || e.rotation >= m_rotations || (e.mirror && !m_dihedral)) {
    throw Error("no such element of " + name());
  }
  return e.mirror ? m_rotations + e.rotation : e.rotation;
}

int Group::compose(int a, int b) const {
  // r^a f^m * r^b f^n = r^(a + (-1)^m b) f^(m xor n), since f r = r^-1 f.
  const GroupElement x = element(a);
  const GroupElement y = element(b);
  const int n = m_rotations;
  const int turn = ((x.rotation + (x.mirror ? -y.rotation : y.rotation)) % n + n) % n;
  return index({turn, x.mirror != y.mirror});
}

int Group::inverse(int a) const {
  const GroupElement x = element(a);
  if (x.mirror)
    return a;  // every r^k f is a reflection: its own inverse
  return index({(m_rotations - x.rotation) % m_rotations, false});
}

double Group::angle(int index) const {
  return 2.0 * std::numbers::pi * element(index).rotation / m_rotations;
}

bool Group::quarter_turn(int index) const {
  return (4 * element(index).rotation) % m_rotations == 0;
}

int Group::quarter_turns(int index) const {
  if (!quarter_turn(index))
    throw Error("element " + std::to_string(index) + " of " + name() +
                " is not a multiple of 90 degrees");
  return 4 * element(index).rotation / m_rotations;
}

bool Group::exact() const {
  return 4 % m_rotations == 0;
}

Eigen::Matrix2d Group::linear(int index) const {
  double c = 0.0;
  double s = 0.0;
  if (quarter_turn(index)) {
    static constexpr double kCos[4] = {1, 0, -1, 0};
    static constexpr double kSin[4] = {0, 1, 0, -1};
    const int q = quarter_turns(index);
    c = kCos[q];
    s = kSin[q];
  } else {
    c = std::cos(angle(index));
    s = std::sin(angle(index));
  }
  Eigen::Matrix2d rotation;
  rotation << c, s, -s, c;
  if (element(index).mirror)
    rotation.col(0) = -rotation.col(0);  // R * diag(-1, 1)
  return rotation;
}

}  // namespace eq
