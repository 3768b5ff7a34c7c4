// The groups C<N> and D<N> (conventions section 2) against independent oracles: the 2x2
// matrices written from the conventions' formula, escnn's element order, and the
// dihedral relations.
#include "eq/group.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "eq/error.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

std::vector<Group> small_groups() {
  std::vector<Group> groups;
  for (int n = 1; n <= 12; ++n) {
    groups.emplace_back(false, n);
    groups.emplace_back(true, n);
  }
  return groups;
}

std::vector<Group> big_groups() {
  return {Group(false, 17), Group(true, 17),   Group(false, 100),
          Group(true, 64),  Group(false, 360), Group(true, 360)};
}

// The conventions' matrix, written independently: R(t) F^m with R(t) = [[cos t, sin t],
// [-sin t, cos t]] (y down, CCW as displayed) and F = diag(-1, 1); quarter turns from a table.
Eigen::Matrix2d oracle_linear(bool dihedral, int n, int index) {
  const test::OracleElement e = test::oracle_decompose(dihedral, n, index);
  double c = 0.0;
  double s = 0.0;
  if (e.quarter_turns >= 0) {
    const int cos_table[4] = {1, 0, -1, 0};
    const int sin_table[4] = {0, 1, 0, -1};
    c = cos_table[e.quarter_turns];
    s = sin_table[e.quarter_turns];
  } else {
    const double t = 2.0 * std::numbers::pi * e.rotation / n;
    c = std::cos(t);
    s = std::sin(t);
  }
  Eigen::Matrix2d r;
  r << c, s, -s, c;
  Eigen::Matrix2d f = Eigen::Matrix2d::Identity();
  if (e.mirror)
    f(0, 0) = -1.0;
  return r * f;
}

double max_abs(const Eigen::Matrix2d& m) {
  return m.cwiseAbs().maxCoeff();
}

TEST(Group, ParsesNames) {
  EXPECT_EQ(Group::parse("C4").order(), 4);
  EXPECT_EQ(Group::parse("D4").order(), 8);
  EXPECT_EQ(Group::parse("d1").order(), 2);
  EXPECT_EQ(Group::parse("c12").name(), "C12");
  EXPECT_EQ(Group::parse("C360").order(), 360);
  EXPECT_EQ(Group::parse("D360").order(), 720);
  EXPECT_TRUE(Group::parse("D4").dihedral());
  EXPECT_FALSE(Group::parse("C4").dihedral());
  EXPECT_EQ(Group::parse("D6").rotations(), 6);
  EXPECT_THROW(Group::parse("C0"), UsageError);
  EXPECT_THROW(Group::parse("X4"), UsageError);
  EXPECT_THROW(Group::parse("C"), UsageError);
  EXPECT_THROW(Group::parse("C04"), UsageError);
  EXPECT_THROW(Group::parse("C361"), UsageError);
}

TEST(Group, RejectsMalformedNamesNamingThem) {
  for (const char* bad : {"", "C", "D", "4", "E4", "C-1", "C+4", "C4.0", "C 4", " C4", "C4 ", "C4x",
                          "CC4", "C1000", "C99999", "D0", "SO2", "c-4", "C٤"}) {
    try {
      Group::parse(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(Group(false, 0), UsageError);
  EXPECT_THROW(Group(true, -3), UsageError);
  EXPECT_THROW(Group(false, Group::kMaxRotations + 1), UsageError);
  EXPECT_NO_THROW(Group(true, Group::kMaxRotations));
}

TEST(Group, NamesRoundTrip) {
  for (const Group& g : small_groups()) {
    EXPECT_EQ(Group::parse(g.name()), g);
    EXPECT_EQ(g.order(), g.dihedral() ? 2 * g.rotations() : g.rotations());
  }
  for (const Group& g : big_groups())
    EXPECT_EQ(Group::parse(g.name()), g);
}

TEST(Group, ElementOrderIsEscnn) {
  auto all = small_groups();
  auto big = big_groups();
  all.insert(all.end(), big.begin(), big.end());
  for (const Group& g : all) {
    SCOPED_TRACE(g.name());
    for (int i = 0; i < g.order(); ++i) {
      const GroupElement e = g.element(i);
      const test::OracleElement o = test::oracle_decompose(g.dihedral(), g.rotations(), i);
      EXPECT_EQ(e.rotation, o.rotation);
      EXPECT_EQ(e.mirror, o.mirror);
      EXPECT_EQ(g.index(e), i);
      // i >= N is r^(i-N) * f: the product of the rotation and the mirror, mirror acting first.
      if (g.dihedral() && i >= g.rotations()) {
        EXPECT_EQ(g.compose(i - g.rotations(), g.rotations()), i);
      }
    }
    EXPECT_THROW(g.element(-1), Error);
    EXPECT_THROW(g.element(g.order()), Error);
    EXPECT_THROW(g.index({g.rotations(), false}), Error);
    EXPECT_THROW(g.index({-1, false}), Error);
    if (!g.dihedral()) {
      EXPECT_THROW(g.index({0, true}), Error);
    }
  }
}

TEST(Group, LinearMatchesTheConventionsFormula) {
  auto all = small_groups();
  auto big = big_groups();
  all.insert(all.end(), big.begin(), big.end());
  for (const Group& g : all) {
    SCOPED_TRACE(g.name());
    for (int i = 0; i < g.order(); ++i) {
      const Eigen::Matrix2d expected = oracle_linear(g.dihedral(), g.rotations(), i);
      const Eigen::Matrix2d got = g.linear(i);
      EXPECT_LE(max_abs(got - expected), 1e-15) << "element " << i;
      EXPECT_NEAR(std::abs(got.determinant()), 1.0, 1e-12);
      EXPECT_EQ(got.determinant() < 0, g.element(i).mirror);
      const test::OracleElement o = test::oracle_decompose(g.dihedral(), g.rotations(), i);
      EXPECT_EQ(g.quarter_turn(i), o.quarter_turns >= 0);
      if (o.quarter_turns >= 0) {
        EXPECT_EQ(g.quarter_turns(i), o.quarter_turns);
        for (int r = 0; r < 2; ++r) {
          for (int c = 0; c < 2; ++c) {
            const double v = got(r, c);
            EXPECT_TRUE(v == 0.0 || v == 1.0 || v == -1.0) << v;  // exact entries
            EXPECT_EQ(v, expected(r, c));
          }
        }
      } else {
        EXPECT_THROW(g.quarter_turns(i), Error);
      }
      EXPECT_NEAR(g.angle(i), 2.0 * std::numbers::pi * o.rotation / g.rotations(), 1e-15);
      EXPECT_GE(g.angle(i), 0.0);
      EXPECT_LT(g.angle(i), 2.0 * std::numbers::pi);
    }
  }
}

TEST(Group, ExactGroupsAreTheQuarterTurnGroups) {
  const std::set<int> exact_n = {1, 2, 4};
  for (const Group& g : small_groups()) {
    EXPECT_EQ(g.exact(), exact_n.count(g.rotations()) == 1) << g.name();
    bool all_quarter = true;
    for (int i = 0; i < g.order(); ++i)
      all_quarter = all_quarter && g.quarter_turn(i);
    EXPECT_EQ(g.exact(), all_quarter) << g.name();
  }
  // C8 and D12 have exact elements too: the multiples of 90 degrees.
  EXPECT_TRUE(Group::parse("C8").quarter_turn(2));
  EXPECT_FALSE(Group::parse("C8").quarter_turn(1));
  EXPECT_TRUE(Group::parse("D12").quarter_turn(12 + 9));
  EXPECT_FALSE(Group::parse("D12").quarter_turn(12 + 8));
}

// r^1 of C4 sends "right" (1, 0) to "up on screen" (0, -1) with y down: CCW as displayed.
TEST(Group, AngleSenseIsCounterClockwiseAsDisplayed) {
  const Group c4 = Group::parse("C4");
  const Eigen::Vector2d right(1, 0);
  const Eigen::Vector2d up(0, -1);
  const Eigen::Vector2d left(-1, 0);
  const Eigen::Vector2d down(0, 1);
  EXPECT_EQ(c4.linear(1) * right, up);
  EXPECT_EQ(c4.linear(1) * up, left);
  EXPECT_EQ(c4.linear(1) * left, down);
  EXPECT_EQ(c4.linear(2) * right, left);
  EXPECT_EQ(c4.linear(3) * right, down);
  EXPECT_DOUBLE_EQ(c4.angle(1), std::numbers::pi / 2);
  // C8's r^1: 45 degrees CCW as displayed sends right to up-right.
  const Eigen::Vector2d turned = Group::parse("C8").linear(1) * right;
  EXPECT_NEAR(turned.x(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(turned.y(), -std::sqrt(0.5), 1e-15);
}

// D4: f mirrors x; r f is "mirror first, then rotate" (not rotate then mirror).
TEST(Group, MirrorActsFirst) {
  const Group d4 = Group::parse("D4");
  const Eigen::Vector2d right(1, 0);
  EXPECT_EQ(d4.linear(4) * right, Eigen::Vector2d(-1, 0));
  EXPECT_EQ(d4.linear(4) * Eigen::Vector2d(0, 1), Eigen::Vector2d(0, 1));
  // r f (1, 0): f -> (-1, 0), then r -> (0, 1). f r would give (0, -1).
  EXPECT_EQ(d4.linear(5) * right, Eigen::Vector2d(0, 1));
  EXPECT_EQ(d4.linear(5), d4.linear(1) * d4.linear(4));
  EXPECT_NE(d4.linear(5), d4.linear(4) * d4.linear(1));
  // D1 = {e, f}: its one mirror is the mirror of x.
  const Eigen::Matrix2d mirror_x = Eigen::Vector2d(-1.0, 1.0).asDiagonal();
  EXPECT_EQ(Group::parse("D1").linear(1), mirror_x);
}

void check_group_axioms(const Group& g, bool all_triples) {
  SCOPED_TRACE(g.name());
  const int n = g.order();
  // Identity and inverses.
  for (int a = 0; a < n; ++a) {
    EXPECT_EQ(g.compose(0, a), a);
    EXPECT_EQ(g.compose(a, 0), a);
    const int inv = g.inverse(a);
    ASSERT_GE(inv, 0);
    ASSERT_LT(inv, n);
    EXPECT_EQ(g.compose(a, inv), 0);
    EXPECT_EQ(g.compose(inv, a), 0);
    EXPECT_EQ(g.inverse(inv), a);
    EXPECT_LE(max_abs(g.linear(inv) - g.linear(a).inverse()), 1e-12);
    if (g.element(a).mirror) {  // reflections are involutions
      EXPECT_EQ(inv, a);
    }
  }
  // Closure, the matrix product, and a Cayley table with every row a permutation.
  for (int a = 0; a < n; ++a) {
    std::vector<bool> seen(static_cast<std::size_t>(n), false);
    for (int b = 0; b < n; ++b) {
      const int ab = g.compose(a, b);
      ASSERT_GE(ab, 0);
      ASSERT_LT(ab, n);
      EXPECT_FALSE(seen[static_cast<std::size_t>(ab)]);
      seen[static_cast<std::size_t>(ab)] = true;
      const Eigen::Matrix2d product = oracle_linear(g.dihedral(), g.rotations(), a) *
                                      oracle_linear(g.dihedral(), g.rotations(), b);
      EXPECT_LE(max_abs(g.linear(ab) - product), 1e-12) << a << " * " << b << " = " << ab;
    }
  }
  // Associativity: every triple for small groups, a random sample for big ones.
  if (all_triples) {
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        for (int c = 0; c < n; ++c)
          ASSERT_EQ(g.compose(g.compose(a, b), c), g.compose(a, g.compose(b, c)));
  } else {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> pick(0, n - 1);
    for (int k = 0; k < 20000; ++k) {
      const int a = pick(rng);
      const int b = pick(rng);
      const int c = pick(rng);
      ASSERT_EQ(g.compose(g.compose(a, b), c), g.compose(a, g.compose(b, c)));
    }
  }
  // Faithful: distinct elements act by distinct matrices.
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      EXPECT_GT(max_abs(g.linear(a) - g.linear(b)), 1e-9);
}

TEST(Group, AxiomsOfSmallGroups) {
  for (const Group& g : small_groups())
    check_group_axioms(g, true);
}

TEST(Group, AxiomsOfBigGroups) {
  for (const Group& g : big_groups())
    check_group_axioms(g, false);
}

// The defining relations of D<N>: r^N = e, f^2 = e, f r f = r^-1.
TEST(Group, DihedralRelations) {
  for (int n = 1; n <= 12; ++n) {
    const Group g(true, n);
    const int r = n == 1 ? 0 : 1;
    const int f = n;
    int power = 0;
    for (int k = 0; k < n; ++k)
      power = g.compose(r, power);
    EXPECT_EQ(power, 0);
    EXPECT_EQ(g.compose(f, f), 0);
    EXPECT_EQ(g.compose(f, g.compose(r, f)), g.inverse(r));
    // r^k f = f r^-k.
    for (int k = 0; k < n; ++k)
      EXPECT_EQ(g.compose(k, f), g.compose(f, g.inverse(k)));
  }
}

// The subgroup chain used by the tools: C4 inside D4, C2 inside C4 by index.
TEST(Group, CyclicIsTheRotationSubgroupOfDihedral) {
  for (int n = 1; n <= 12; ++n) {
    const Group c(false, n);
    const Group d(true, n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        EXPECT_EQ(c.compose(a, b), d.compose(a, b));
  }
}

}  // namespace
}  // namespace eq
