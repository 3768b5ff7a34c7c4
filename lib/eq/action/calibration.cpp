#include "eq/action/calibration.hpp"

#include <cmath>

#include "eq/canvas.hpp"
#include "eq/diagnostics.hpp"
#include "eq/error.hpp"

namespace eq::action {
namespace {

const char* kAffineShape = "[[a, b, c], [d, e, f]] in finite numbers, invertible";

Affine2 read_affine(const Json& value, const std::string& where) {
  Eigen::Matrix<double, 2, 3> rows;
  bool good = value.is_array() && value.size() == 2;
  for (int r = 0; good && r < 2; ++r) {
    const Json& row = value[static_cast<std::size_t>(r)];
    good = row.is_array() && row.size() == 3;
    for (int c = 0; good && c < 3; ++c) {
      const Json& v = row[static_cast<std::size_t>(c)];
      good = v.is_number() && std::isfinite(v.get<double>());
      if (good) {
        rows(r, c) = v.get<double>();
      }
    }
  }
  if (good) {
    good = std::abs(rows.leftCols<2>().determinant()) > 1e-300;
  }
  if (!good) {
    throw Error(where + " must be " + kAffineShape + ", not " + show(value));
  }
  return Affine2::from_rows(rows);
}

Json affine_json(const Affine2& map) {
  const auto rows = map.rows();
  Json out = Json::array();
  for (int r = 0; r < 2; ++r) {
    out.push_back(Json::array({rows(r, 0), rows(r, 1), rows(r, 2)}));
  }
  return out;
}

// {"bounds": [[x0, x1], [y0, y1], [z0, z1]], "pixel_size": s}.
void read_bounds(const Json& json, const std::string& where, Calibration& out) {
  const Json& bounds = json.at("bounds");
  bool good = bounds.is_array() && (bounds.size() == 2 || bounds.size() == 3);
  for (std::size_t i = 0; good && i < bounds.size(); ++i) {
    good = bounds[i].is_array() && bounds[i].size() == 2 && bounds[i][0].is_number() &&
           bounds[i][1].is_number() && bounds[i][0].get<double>() < bounds[i][1].get<double>();
  }
  if (!good) {
    throw Error(where +
                ": \"bounds\" must be [[x_min, x_max], [y_min, y_max], [z_min, z_max]], not " +
                show(bounds));
  }
  if (!json.contains("pixel_size") || !json["pixel_size"].is_number() ||
      !(json["pixel_size"].get<double>() > 0)) {
    throw Error(where + ": \"bounds\" needs \"pixel_size\", a positive number (metres per pixel)" +
                (json.contains("pixel_size") ? ", not " + show(json["pixel_size"]) : ""));
  }
  const double s = json["pixel_size"].get<double>();
  Eigen::Matrix<double, 2, 3> rows;
  rows << s, 0, bounds[0][0].get<double>(), 0, s, bounds[1][0].get<double>();
  out.observation = Affine2::from_rows(rows);
  if (bounds.size() == 3) {
    out.z_min = bounds[2][0].get<double>();
  }
}

}  // namespace

Calibration Calibration::from_json(const Json& json, const std::string& where) {
  if (!json.is_object()) {
    throw Error(where +
                " must be an object {\"pixel_to_world\": [[a, b, c], [d, e, f]]} or "
                "{\"bounds\": ..., \"pixel_size\": s}, not " +
                show(json));
  }
  const std::vector<std::string> keys = {
      "pixel_to_world", "canonical_pixel_to_world", "bounds", "pixel_size", "z_min", "approximate"};
  for (const auto& [key, value] : json.items()) {
    bool known = false;
    for (const auto& k : keys) {
      known = known || k == key;
    }
    if (!known) {
      throw Error(where + " has an unknown member \"" + key + "\"" + did_you_mean(key, keys));
    }
  }
  Calibration out;
  if (json.contains("bounds") == json.contains("pixel_to_world")) {
    throw Error(where + " must give either \"pixel_to_world\" or \"bounds\" with \"pixel_size\"");
  }
  if (json.contains("bounds")) {
    read_bounds(json, where, out);
  } else {
    if (json.contains("pixel_size")) {
      throw Error(where + ": \"pixel_size\" goes with \"bounds\", not with \"pixel_to_world\"");
    }
    out.observation = read_affine(json["pixel_to_world"], where + ": \"pixel_to_world\"");
  }
  if (json.contains("canonical_pixel_to_world")) {
    out.canonical =
        read_affine(json["canonical_pixel_to_world"], where + ": \"canonical_pixel_to_world\"");
  }
  if (json.contains("z_min")) {
    if (!json["z_min"].is_number() || !std::isfinite(json["z_min"].get<double>())) {
      throw Error(where + ": \"z_min\" must be a number, not " + show(json["z_min"]));
    }
    out.z_min = json["z_min"].get<double>();
  }
  if (json.contains("approximate")) {
    if (!json["approximate"].is_string() || json["approximate"].get<std::string>().empty()) {
      throw Error(where + ": \"approximate\" must be a sentence saying why, not " +
                  show(json["approximate"]));
    }
    out.approximation = json["approximate"].get<std::string>();
  }
  return out;
}

Json Calibration::to_json() const {
  Json out = Json::object();
  out["pixel_to_world"] = affine_json(observation);
  if (canonical) {
    out["canonical_pixel_to_world"] = affine_json(*canonical);
  }
  out["z_min"] = z_min;
  if (!approximation.empty()) {
    out["approximate"] = approximation;
  }
  return out;
}

Affine2 Calibration::canonical_for(const TransformRecord& record) const {
  if (canonical) {
    return *canonical;
  }
  // The canvas without the translation canonicalizer's shift: every canonical image is read
  // with one calibration, whatever shift centred it (see calibration.hpp).
  return observation * make_canvas(record.input_size, record.spec.canvas).placement().inverse();
}

double Calibration::pixel_size() const {
  return std::sqrt(std::abs(observation.linear().determinant()));
}

Calibration canvas_calibration(const Calibration& calibration, const TransformRecord& record) {
  Calibration out = calibration;
  out.observation = calibration.observation * record_canvas(record).placement().inverse();
  return out;
}

FrameMap frame_map_for(const TransformRecord& record, bool inverse,
                       const Calibration* calibration) {
  FrameMap map(inverse ? record.to_canonical : record.from_canonical);
  map.source_size = inverse ? record.input_size : record.canonical_size;
  map.destination_size = inverse ? record.canonical_size : record.input_size;
  if (calibration) {
    const Affine2 canon = calibration->canonical_for(record);
    const Affine2& source = inverse ? calibration->observation : canon;
    const Affine2& destination = inverse ? canon : calibration->observation;
    WorldMap world;
    world.planar = destination * map.pixels * source.inverse();
    world.destination_calibration = destination;
    world.z_min = calibration->z_min;
    world.approximation = calibration->approximation;
    world.reverse_half_turn = inverse;
    map.world = world;
  }
  return map;
}

}  // namespace eq::action
