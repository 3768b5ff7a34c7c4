#include "scene.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace sim {

namespace {

// Uniform in [lo, hi) from the generator's raw bits: the same numbers on every standard library
// (std::uniform_real_distribution's algorithm is the implementation's choice).
double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

double radians(double degrees) {
  return degrees * kPi / 180.0;
}

Pose turned(const Pose& p, double turn) {
  const double c = std::cos(turn), s = std::sin(turn);
  return {c * p.x - s * p.y, s * p.x + c * p.y, wrap_angle(p.yaw + turn)};
}

using Corners = std::array<std::array<double, 2>, 4>;

Corners box_corners(const Pose& pose, const Box& box, double scale, double margin) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double hx = box.hx * scale + margin, hy = box.hy * scale + margin;
  const double cx = box.cx * scale, cy = box.cy * scale;
  Corners out{};
  const double signs[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (int k = 0; k < 4; ++k) {
    const double u = cx + signs[k][0] * hx, v = cy + signs[k][1] * hy;
    out[k] = {pose.x + c * u - s * v, pose.y + s * u + c * v};
  }
  return out;
}

// Separating-axis test of two convex quadrilaterals.
bool quads_overlap(const Corners& a, const Corners& b) {
  for (const Corners* q : {&a, &b}) {
    for (int k = 0; k < 4; ++k) {
      const auto& p0 = (*q)[k];
      const auto& p1 = (*q)[(k + 1) % 4];
      const double nx = p0[1] - p1[1], ny = p1[0] - p0[0];
      double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
      for (const auto& p : a) {
        const double d = nx * p[0] + ny * p[1];
        amin = std::min(amin, d);
        amax = std::max(amax, d);
      }
      for (const auto& p : b) {
        const double d = nx * p[0] + ny * p[1];
        bmin = std::min(bmin, d);
        bmax = std::max(bmax, d);
      }
      if (amax < bmin || bmax < amin)
        return false;
    }
  }
  return true;
}

Pose pose_from_json(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3)
    throw std::invalid_argument(what + " is not [x, y, yaw]: " + j.dump());
  Pose p;
  double* fields[3] = {&p.x, &p.y, &p.yaw};
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number() || !std::isfinite(j[k].get<double>()))
      throw std::invalid_argument(what + " has a value that is not a finite number: " + j.dump());
    *fields[k] = j[k].get<double>();
  }
  if (std::hypot(p.x, p.y) > kPlacementRadius + 1e-9)
    throw std::invalid_argument(what + " lies " + std::to_string(std::hypot(p.x, p.y)) +
                                " m from the table centre, beyond the " +
                                std::to_string(kPlacementRadius) + " m the camera keeps in view");
  return p;
}

}  // namespace

double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a <= 0)
    a += 2 * kPi;
  return a - kPi;
}

Pose Scene::block(int i) const {
  return turned(blocks[static_cast<std::size_t>(i)], turn);
}
Pose Scene::pad(int i) const {
  return turned(pads[static_cast<std::size_t>(i)], turn);
}

std::array<Corners, 2> footprint(const Pose& pose, double scale, double margin) {
  return {box_corners(pose, kArm, scale, margin), box_corners(pose, kFoot, scale, margin)};
}

bool overlap(const Pose& a, double scale_a, const Pose& b, double scale_b, double margin) {
  const auto fa = footprint(a, scale_a, margin / 2), fb = footprint(b, scale_b, margin / 2);
  for (const auto& qa : fa)
    for (const auto& qb : fb)
      if (quads_overlap(qa, qb))
        return true;
  return false;
}

SetSpec parse_set(const std::string& text) {
  if (text == "seen")
    return {SetKind::seen, 0};
  if (text == "unseen-90")
    return {SetKind::unseen90, 0};
  if (text == "unseen-any")
    return {SetKind::unseen_any, 0};
  if (text.rfind("angle:", 0) == 0) {
    std::size_t used = 0;
    double degrees = 0;
    try {
      degrees = std::stod(text.substr(6), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text.size() - 6 || !std::isfinite(degrees))
      throw std::invalid_argument("the set '" + text + "' has no angle in degrees after angle:");
    return {SetKind::angle, degrees};
  }
  throw std::invalid_argument("unknown set '" + text +
                              "' (seen, unseen-90, unseen-any or angle:DEGREES)");
}

Scene sample_scene(std::uint64_t seed, int n, const SetSpec& set, const std::string& prefix) {
  // One generator per scene, seeded by (seed, n): scene n is the same whatever the count, and
  // the same layout in every set.
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(n), 0x5eedu};
  std::mt19937_64 rng(seq);
  Scene scene;
  char name[32];
  std::snprintf(name, sizeof name, "%04d", n);
  scene.id = prefix + name;
  for (;;) {  // rejection sampling: a layout whose four Ls do not touch
    std::array<Pose, 2 * kBlocks> poses;
    for (auto& p : poses) {
      double x, y;
      do {
        x = uniform(rng, -kPlacementRadius, kPlacementRadius);
        y = uniform(rng, -kPlacementRadius, kPlacementRadius);
      } while (std::hypot(x, y) > kPlacementRadius);
      p = {x, y, uniform(rng, -kLayoutYaw, kLayoutYaw)};
    }
    bool ok = true;
    for (std::size_t a = 0; a < poses.size() && ok; ++a)
      for (std::size_t b = a + 1; b < poses.size() && ok; ++b)
        ok = !overlap(poses[a], a < kBlocks ? 1.0 : kPadScale, poses[b],
                      b < kBlocks ? 1.0 : kPadScale, kGap);
    if (!ok)
      continue;
    for (int i = 0; i < kBlocks; ++i) {
      scene.blocks[static_cast<std::size_t>(i)] = poses[static_cast<std::size_t>(i)];
      scene.pads[static_cast<std::size_t>(i)] = poses[static_cast<std::size_t>(kBlocks + i)];
    }
    break;
  }
  const double seen_turn = uniform(rng, radians(-10), radians(10));
  // Drawn whatever the set, so that every set's scene n has the same layout and seen turn.
  const double quarter = static_cast<double>(1 + (rng() % 3)) * kPi / 2;
  const double any = uniform(rng, radians(30), radians(330));
  switch (set.kind) {
    case SetKind::seen:
      scene.turn = seen_turn;
      break;
    case SetKind::unseen90:
      scene.turn = seen_turn + quarter;
      break;
    case SetKind::unseen_any:
      scene.turn = seen_turn + any;
      break;
    case SetKind::angle:
      scene.turn = seen_turn + radians(set.degrees);
      break;
  }
  scene.turn = wrap_angle(scene.turn);
  return scene;
}

nlohmann::json to_json(const Scene& scene) {
  nlohmann::json j;
  j["id"] = scene.id;
  j["turn"] = scene.turn;
  for (const char* key : {"blocks", "pads"}) {
    const auto& poses = std::string(key) == "blocks" ? scene.blocks : scene.pads;
    nlohmann::json list = nlohmann::json::array();
    for (const Pose& p : poses)
      list.push_back({p.x, p.y, p.yaw});
    j[key] = list;
  }
  return j;
}

Scene scene_from_json(const nlohmann::json& j) {
  if (!j.is_object())
    throw std::invalid_argument("a scene is a JSON object, not " + j.dump());
  Scene scene;
  if (j.contains("id")) {
    if (!j["id"].is_string())
      throw std::invalid_argument("its \"id\" is not a string");
    scene.id = j["id"].get<std::string>();
  }
  if (!j.contains("turn") || !j["turn"].is_number() || !std::isfinite(j["turn"].get<double>()))
    throw std::invalid_argument("its \"turn\" is missing or not a finite number (radians)");
  scene.turn = j["turn"].get<double>();
  for (const char* key : {"blocks", "pads"}) {
    if (!j.contains(key) || !j[key].is_array() || j[key].size() != kBlocks)
      throw std::invalid_argument(std::string("its \"") + key + "\" is not a list of " +
                                  std::to_string(kBlocks) + " poses [x, y, yaw]");
    auto& poses = std::string(key) == "blocks" ? scene.blocks : scene.pads;
    for (int i = 0; i < kBlocks; ++i)
      poses[static_cast<std::size_t>(i)] = pose_from_json(
          j[key][static_cast<std::size_t>(i)], std::string(key) + "[" + std::to_string(i) + "]");
  }
  for (int a = 0; a < 2 * kBlocks; ++a)
    for (int b = a + 1; b < 2 * kBlocks; ++b) {
      const Pose& pa = a < kBlocks ? scene.blocks[static_cast<std::size_t>(a)]
                                   : scene.pads[static_cast<std::size_t>(a - kBlocks)];
      const Pose& pb = b < kBlocks ? scene.blocks[static_cast<std::size_t>(b)]
                                   : scene.pads[static_cast<std::size_t>(b - kBlocks)];
      if (overlap(pa, a < kBlocks ? 1.0 : kPadScale, pb, b < kBlocks ? 1.0 : kPadScale, 0.0))
        throw std::invalid_argument("two of its objects overlap (" + std::to_string(a) + " and " +
                                    std::to_string(b) + ": blocks first, then pads)");
    }
  return scene;
}

}  // namespace sim
