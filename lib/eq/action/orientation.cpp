#include "eq/action/orientation.hpp"

#include <cmath>
#include <numbers>
#include <optional>

#include "eq/action/rotation.hpp"
#include "eq/error.hpp"

namespace eq::action {
namespace {

enum class Motion { absolute, base_delta, tool_delta, invariant };
enum class Representation { quaternion, axis_angle, euler, matrix };

const std::vector<std::string> kMotions = {"absolute", "base_delta", "tool_delta", "invariant"};

Motion parse_motion(Attributes& attributes) {
  const std::string m = attributes.choice("motion", kMotions, "absolute");
  return m == "absolute"     ? Motion::absolute
         : m == "base_delta" ? Motion::base_delta
         : m == "tool_delta" ? Motion::tool_delta
                             : Motion::invariant;
}

std::string motion_name(Motion m) {
  return kMotions[static_cast<std::size_t>(m)];
}

Json array_json(const double* v, std::size_t n) {
  Json out = Json::array();
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(float_json(v[i]));
  }
  return out;
}

// The world turn as a matrix and a quaternion, after the checks every orientation needs.
struct Turn {
  Eigen::Matrix3d rz;
  Eigen::Quaterniond qz;
};

Turn world_turn(const FrameMap& map, Motion motion, const std::string& where,
                const std::string& type) {
  if (!map.world && (motion == Motion::tool_delta || motion == Motion::invariant)) {
    if (map.pixels.mirrors()) {
      throw Error(where +
                  ": the transform mirrors the image (a D<N> mirror element), and a 3-D "
                  "orientation of a handed gripper has no mirror image; use a C<N> group");
    }
    return {Eigen::Matrix3d::Identity(), Eigen::Quaterniond::Identity()};
  }
  const WorldMap& world = map.require_world(where, type);
  world.require_rotation(where);
  const double phi = world.quaternion_angle();
  Eigen::Matrix3d rz = world.linear3();
  return {rz, Eigen::Quaterniond(std::cos(phi / 2), 0.0, 0.0, std::sin(phi / 2))};
}

// How one representation reads, maps and writes its numbers.
class Format {
 public:
  Representation representation = Representation::quaternion;
  bool wxyz = false;
  EulerAxes axes;
  bool degrees = false;

  static Format parse(Representation representation, Attributes& attributes) {
    Format f;
    f.representation = representation;
    if (representation == Representation::quaternion) {
      f.wxyz = attributes.choice("order", {"xyzw", "wxyz"}, "xyzw") == "wxyz";
    } else if (representation == Representation::euler) {
      f.axes = EulerAxes::parse(attributes.text("axes").value_or("xyz"), attributes.where());
      f.degrees = attributes.choice("units", {"rad", "deg"}, "rad") == "deg";
    }
    return f;
  }

  void describe(Json& field) const {
    if (representation == Representation::quaternion) {
      field["order"] = wxyz ? "wxyz" : "xyzw";
    } else if (representation == Representation::euler) {
      field["axes"] = axes.name();
      field["units"] = degrees ? "deg" : "rad";
    }
  }

  std::size_t count() const {
    switch (representation) {
      case Representation::quaternion:
        return 4;
      case Representation::matrix:
        return 9;
      default:
        return 3;
    }
  }

  std::string shape() const {
    switch (representation) {
      case Representation::quaternion:
        return wxyz ? "[w, x, y, z] numbers" : "[x, y, z, w] numbers";
      case Representation::axis_angle:
        return "[wx, wy, wz] numbers";
      case Representation::euler:
        return "3 Euler angles (" + axes.name() + ")";
      default:
        return "a 3x3 rotation matrix (nested or 9 numbers)";
    }
  }

  // The numbers of a value (a nested matrix flattened row by row).
  std::vector<double> read(const Json& value, const std::string& where) const {
    if (representation == Representation::matrix && value.is_array() && value.size() == 3 &&
        value[0].is_array()) {
      std::vector<double> out;
      for (const auto& row : value) {
        const auto r = read_numbers(row, 3, where, shape());
        out.insert(out.end(), r.begin(), r.end());
      }
      return out;
    }
    auto v = read_numbers(value, count(), where, shape());
    if (representation == Representation::quaternion) {
      double norm = 0.0;
      for (double x : v) {
        norm += x * x;
      }
      if (!(norm > 1e-12)) {
        throw Error(where + " must be a quaternion of non-zero norm, not " + show(value));
      }
    }
    if (representation == Representation::matrix) {
      check_rotation_matrix(matrix(v), where);
    }
    return v;
  }

  // The numbers as a value laid out like `like`.
  Json write(const std::vector<double>& v, const Json& like) const {
    if (representation == Representation::matrix && like.is_array() && like.size() == 3 &&
        like[0].is_array()) {
      Json out = Json::array();
      for (std::size_t r = 0; r < 3; ++r) {
        out.push_back(array_json(v.data() + 3 * r, 3));
      }
      return out;
    }
    return array_json(v.data(), v.size());
  }

  Eigen::Quaterniond quaternion(const std::vector<double>& v) const {
    return wxyz ? Eigen::Quaterniond(v[0], v[1], v[2], v[3])
                : Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
  }

  std::vector<double> quaternion_numbers(const Eigen::Quaterniond& q) const {
    return wxyz ? std::vector<double>{q.w(), q.x(), q.y(), q.z()}
                : std::vector<double>{q.x(), q.y(), q.z(), q.w()};
  }

  static Eigen::Matrix3d matrix(const std::vector<double>& v) {
    Eigen::Matrix3d r;
    r << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
    return r;
  }

  Eigen::Vector3d radians(const std::vector<double>& v) const {
    const double k = degrees ? std::numbers::pi / 180.0 : 1.0;
    return Eigen::Vector3d(v[0], v[1], v[2]) * k;
  }

  // The rotation the numbers stand for, as a unit quaternion (for distances).
  Eigen::Quaterniond rotation(const std::vector<double>& v) const {
    switch (representation) {
      case Representation::quaternion:
        return quaternion(v).normalized();
      case Representation::axis_angle:
        return axis_angle_to_quaternion(Eigen::Vector3d(v[0], v[1], v[2]));
      case Representation::euler:
        return Eigen::Quaterniond(euler_to_matrix(radians(v), axes));
      default:
        return Eigen::Quaterniond(matrix(v));
    }
  }

  // The numbers mapped by the turn for an absolute or base_delta motion.
  std::vector<double> map(const std::vector<double>& v, const Turn& turn, Motion motion) const {
    const bool absolute = motion == Motion::absolute;
    switch (representation) {
      case Representation::quaternion: {
        const Eigen::Quaterniond q = quaternion(v);
        return quaternion_numbers(absolute ? turn.qz * q : turn.qz * q * turn.qz.conjugate());
      }
      case Representation::axis_angle: {
        const Eigen::Vector3d w(v[0], v[1], v[2]);
        const Eigen::Vector3d out =
            absolute ? quaternion_to_axis_angle(turn.qz * axis_angle_to_quaternion(w))
                     : Eigen::Vector3d(turn.rz * w);
        return {out.x(), out.y(), out.z()};
      }
      case Representation::euler: {
        const Eigen::Matrix3d r = euler_to_matrix(radians(v), axes);
        const Eigen::Matrix3d mapped = absolute
                                           ? Eigen::Matrix3d(turn.rz * r)
                                           : Eigen::Matrix3d(turn.rz * r * turn.rz.transpose());
        const Eigen::Vector3d e =
            matrix_to_euler(mapped, axes) * (degrees ? 180.0 / std::numbers::pi : 1.0);
        return {e.x(), e.y(), e.z()};
      }
      default: {
        const Eigen::Matrix3d r = matrix(v);
        const Eigen::Matrix3d m = absolute ? Eigen::Matrix3d(turn.rz * r)
                                           : Eigen::Matrix3d(turn.rz * r * turn.rz.transpose());
        std::vector<double> out;
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) {
            out.push_back(m(i, j));
          }
        }
        return out;
      }
    }
  }

  double distance(const std::vector<double>& a, const std::vector<double>& b) const {
    const double d = rotation_distance(rotation(a), rotation(b));
    return representation == Representation::euler && degrees ? d * 180.0 / std::numbers::pi : d;
  }
};

class OrientationType : public FieldType {
 public:
  OrientationType(std::string name, Format format, Motion motion)
      : m_name(std::move(name)), m_format(format), m_motion(motion) {}

  int components() const override { return static_cast<int>(m_format.count()); }
  bool needs_world() const override {
    return m_motion == Motion::absolute || m_motion == Motion::base_delta;
  }
  Unit unit() const override {
    return m_format.representation == Representation::euler && m_format.degrees ? Unit::degree
                                                                                : Unit::radian;
  }

  Json apply(const Json& value, const FrameMap& map, const std::string& where) const override {
    const std::vector<double> v = m_format.read(value, where);
    const Turn turn = world_turn(map, m_motion, where, m_name);
    if (m_motion == Motion::tool_delta || m_motion == Motion::invariant) {
      return m_format.write(v, value);
    }
    return m_format.write(m_format.map(v, turn, m_motion), value);
  }

  double distance(const Json& a, const Json& b, const std::string& where) const override {
    return m_format.distance(m_format.read(a, where), m_format.read(b, where));
  }

  void describe(Json& field) const override {
    m_format.describe(field);
    field["motion"] = motion_name(m_motion);
  }

 private:
  std::string m_name;
  Format m_format;
  Motion m_motion;
};

template <Representation kRepresentation>
std::shared_ptr<const FieldType> parse_orientation(Attributes& attributes) {
  static const char* const names[] = {"quaternion", "axis_angle", "euler", "rotation_matrix"};
  const Format format = Format::parse(kRepresentation, attributes);
  const Motion motion = parse_motion(attributes);
  return std::make_shared<OrientationType>(names[static_cast<int>(kRepresentation)], format,
                                           motion);
}

class PoseType : public FieldType {
 public:
  PoseType(Format format, std::string rotation, Motion motion, bool z_from_heightmap)
      : m_format(format),
        m_rotation(std::move(rotation)),
        m_motion(motion),
        m_z_from_heightmap(z_from_heightmap) {}

  int components() const override { return static_cast<int>(3 + m_format.count()); }
  bool needs_world() const override {
    return m_motion == Motion::absolute || m_motion == Motion::base_delta;
  }
  Unit unit() const override { return Unit::world; }

  Json apply(const Json& value, const FrameMap& map, const std::string& where) const override {
    Parts parts = split(value, where);
    const Turn turn = world_turn(map, m_motion, where, "pose");
    if (m_motion == Motion::absolute || m_motion == Motion::base_delta) {
      const WorldMap& world = *map.world;
      const Eigen::Vector2d xy(parts.position[0], parts.position[1]);
      const Eigen::Vector2d mapped =
          m_motion == Motion::absolute ? world.planar.apply(xy) : world.planar.apply_vector(xy);
      parts.position[0] = mapped.x();
      parts.position[1] = mapped.y();
      if (m_motion == Motion::absolute && m_z_from_heightmap) {
        if (const auto z = map.height_at(mapped)) {
          parts.position[2] = *z;
        }
      }
      parts.orientation = m_format.map(parts.orientation, turn, m_motion);
    }
    return join(parts, value);
  }

  double distance(const Json& a, const Json& b, const std::string& where) const override {
    // Position and angle in one number: metres (or the world's unit) plus radians.
    const std::vector<Measure> parts = measure(a, b, where, Comparison{});
    return parts[0].distance + parts[1].distance;
  }

  // The audit's distances: the position in world units and the orientation in radians (or
  // degrees), each against its own tolerance.
  std::vector<Measure> measure(const Json& a, const Json& b, const std::string& where,
                               const Comparison&) const override {
    const Parts pa = split(a, where);
    const Parts pb = split(b, where);
    double sum = 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
      sum += (pa.position[i] - pb.position[i]) * (pa.position[i] - pb.position[i]);
    }
    const Unit angle_unit = m_format.representation == Representation::euler && m_format.degrees
                                ? Unit::degree
                                : Unit::radian;
    return {{"position", Unit::world, std::sqrt(sum)},
            {"orientation", angle_unit, m_format.distance(pa.orientation, pb.orientation)}};
  }

  void describe(Json& field) const override {
    field["rotation"] = m_rotation;
    m_format.describe(field);
    field["motion"] = motion_name(m_motion);
    field["z"] = m_z_from_heightmap ? "heightmap" : "keep";
  }

 private:
  struct Parts {
    std::vector<double> position;
    std::vector<double> orientation;
  };

  std::string shape() const {
    return "a pose [x, y, z, ...] of " + std::to_string(3 + m_format.count()) +
           " numbers or [[x, y, z], " + m_format.shape() + "]";
  }

  Parts split(const Json& value, const std::string& where) const {
    Parts parts;
    if (value.is_array() && value.size() == 2 && value[0].is_array()) {
      parts.position = read_numbers(value[0], 3, where + " position", "[x, y, z] numbers");
      parts.orientation = m_format.read(value[1], where + " orientation");
      return parts;
    }
    const std::size_t n = 3 + m_format.count();
    const auto v = read_numbers(value, n, where, shape());
    parts.position.assign(v.begin(), v.begin() + 3);
    parts.orientation.assign(v.begin() + 3, v.end());
    if (m_format.representation == Representation::quaternion) {
      m_format.read(Json(parts.orientation), where + " orientation");  // the norm check
    } else if (m_format.representation == Representation::matrix) {
      check_rotation_matrix(Format::matrix(parts.orientation), where + " orientation");
    }
    return parts;
  }

  Json join(const Parts& parts, const Json& like) const {
    if (like.is_array() && like.size() == 2 && like[0].is_array()) {
      return Json::array(
          {array_json(parts.position.data(), 3), m_format.write(parts.orientation, like[1])});
    }
    std::vector<double> all = parts.position;
    all.insert(all.end(), parts.orientation.begin(), parts.orientation.end());
    return array_json(all.data(), all.size());
  }

  Format m_format;
  std::string m_rotation;
  Motion m_motion;
  bool m_z_from_heightmap;
};

std::shared_ptr<const FieldType> parse_pose(Attributes& attributes) {
  const std::string rotation = attributes.choice(
      "rotation", {"quaternion", "axis_angle", "euler", "rotation_matrix"}, "quaternion");
  const Representation representation = rotation == "quaternion"   ? Representation::quaternion
                                        : rotation == "axis_angle" ? Representation::axis_angle
                                        : rotation == "euler"      ? Representation::euler
                                                                   : Representation::matrix;
  const Format format = Format::parse(representation, attributes);
  const Motion motion = parse_motion(attributes);
  const bool heightmap = attributes.choice("z", {"keep", "heightmap"}, "keep") == "heightmap";
  if (heightmap && motion != Motion::absolute) {
    attributes.bad("z", "\"keep\" for a pose whose motion is not absolute");
  }
  return std::make_shared<PoseType>(format, rotation, motion, heightmap);
}

}  // namespace

FieldTypeInfo quaternion_type() {
  return {"quaternion",
          "a 3-D orientation as a quaternion (order=xyzw|wxyz, "
          "motion=absolute|base_delta|tool_delta|invariant)",
          {"order", "motion"},
          parse_orientation<Representation::quaternion>};
}

FieldTypeInfo axis_angle_type() {
  return {"axis_angle",
          "a 3-D orientation or rotation delta as an axis-angle vector (motion=...)",
          {"motion"},
          parse_orientation<Representation::axis_angle>};
}

FieldTypeInfo euler_type() {
  return {"euler",
          "3-D Euler angles (axes=xyz|XYZ|zyz|..., lowercase extrinsic, uppercase intrinsic; "
          "units=rad|deg; motion=...)",
          {"axes", "units", "motion"},
          parse_orientation<Representation::euler>};
}

FieldTypeInfo rotation_matrix_type() {
  return {"rotation_matrix",
          "a 3x3 rotation matrix, nested or 9 numbers row by row (motion=...)",
          {"motion"},
          parse_orientation<Representation::matrix>};
}

FieldTypeInfo pose_type() {
  return {"pose",
          "a position and an orientation, flat or [[x,y,z],o] (rotation=quaternion|axis_angle|"
          "euler|rotation_matrix, motion=..., z=keep|heightmap)",
          {"rotation", "order", "axes", "units", "motion", "z"},
          parse_pose};
}

}  // namespace eq::action
