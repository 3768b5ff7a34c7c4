#pragma once
// The planar groups C<N> and D<N> and their elements (conventions section 2).
//
// Elements are numbered as escnn numbers them. For C<N>, index k in [0, N) is the rotation
// r^k by 2*pi*k/N (CCW as displayed). For D<N>, index i < N is r^i and index i >= N is
// r^(i-N) * f, where f mirrors x about the centre: mirror first, then rotate.
// Elements whose angle is a multiple of 90 degrees act on pixel grids by exact permutations.

#include <Eigen/Dense>
#include <string>

namespace eq {

struct GroupElement {
  int rotation = 0;     // k in [0, N): the rotation r^k
  bool mirror = false;  // true for r^k * f
};

class Group {
 public:
  static constexpr int kMaxRotations = 360;

  // Parses "C4", "D8" (a lowercase letter is accepted). Throws eq::UsageError naming the bad
  // value when the name is not C<N> or D<N> with 1 <= N <= kMaxRotations.
  static Group parse(const std::string& name);
  Group(bool dihedral, int rotations);

  std::string name() const;
  int order() const { return m_dihedral ? 2 * m_rotations : m_rotations; }
  int rotations() const { return m_rotations; }
  bool dihedral() const { return m_dihedral; }

  GroupElement element(int index) const;
  int index(GroupElement element) const;
  // The product a * b (b acts first, then a), as an index.
  int compose(int a, int b) const;
  int inverse(int a) const;

  // The rotation part's angle 2*pi*k/N in radians, in [0, 2*pi).
  double angle(int index) const;
  // True when the rotation part is a multiple of 90 degrees: the element permutes a square grid.
  bool quarter_turn(int index) const;
  // Number of quarter turns (0..3) of a quarter_turn element.
  int quarter_turns(int index) const;
  // True when every element is a quarter_turn: C1 C2 C4 D1 D2 D4.
  bool exact() const;

  // How the element acts on pixel offsets from the centre (y down): R(angle) * F^mirror with
  // R(t) = [[cos t, sin t], [-sin t, cos t]] and F = diag(-1, 1). Entries of quarter turns are
  // exactly 0 or +-1.
  Eigen::Matrix2d linear(int index) const;

  bool operator==(const Group& other) const = default;

 private:
  void check_index(int index) const;

  bool m_dihedral;
  int m_rotations;
};

}  // namespace eq
