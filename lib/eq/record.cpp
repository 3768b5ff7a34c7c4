#include "eq/record.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <numbers>
#include <sstream>

#include "eq/error.hpp"
#include "eq/json_limits.hpp"

namespace eq {
namespace {

using nlohmann::json;

const char* const kKnownKeys[] = {
    "group",      "element",        "g_est",          "angle",  "angle_deg",     "mirror",
    "input_size", "canonical_size", "canvas",         "fill",   "interpolation", "disk_mask",
    "exact",      "to_canonical",   "from_canonical", "scorer", "scores",        "margin",
    "ambiguous",  "tie_tolerance",  "translation",    "shift"};

json size_json(cv::Size s) {
  return json::array({s.width, s.height});
}

json matrix_json(const Affine2& a) {
  Eigen::Matrix<double, 2, 3> r = a.rows();
  r = r.unaryExpr([](double v) { return v == 0.0 ? 0.0 : v; });  // no "-0.0" in records
  return json::array(
      {json::array({r(0, 0), r(0, 1), r(0, 2)}), json::array({r(1, 0), r(1, 1), r(1, 2)})});
}

const json& require(const json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end())
    throw Error(std::string("the transform record has no \"") + key + "\"");
  return *it;
}

[[noreturn]] void bad(const char* key, const std::string& expected, const json& got) {
  throw Error(std::string("the transform record's \"") + key + "\" must be " + expected + ", not " +
              got.dump());
}

double number(const json& j, const char* key) {
  const json& v = require(j, key);
  if (!v.is_number())
    bad(key, "a number", v);
  return v.get<double>();
}

bool boolean(const json& j, const char* key) {
  const json& v = require(j, key);
  if (!v.is_boolean())
    bad(key, "true or false", v);
  return v.get<bool>();
}

std::string text(const json& j, const char* key) {
  const json& v = require(j, key);
  if (!v.is_string())
    bad(key, "a string", v);
  return v.get<std::string>();
}

cv::Size size_of(const json& j, const char* key) {
  const json& v = require(j, key);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer() ||
      v[0].get<long long>() < 1 || v[1].get<long long>() < 1 || v[0].get<long long>() > (1 << 20) ||
      v[1].get<long long>() > (1 << 20)) {
    bad(key, "[width, height] in positive integers", v);
  }
  return {v[0].get<int>(), v[1].get<int>()};
}

Affine2 matrix_of(const json& j, const char* key) {
  const json& v = require(j, key);
  Eigen::Matrix<double, 2, 3> rows;
  if (!v.is_array() || v.size() != 2)
    bad(key, "[[a, b, c], [d, e, f]]", v);
  for (int r = 0; r < 2; ++r) {
    const json& row = v[r];
    if (!row.is_array() || row.size() != 3)
      bad(key, "[[a, b, c], [d, e, f]]", v);
    for (int c = 0; c < 3; ++c) {
      if (!row[c].is_number() || !std::isfinite(row[c].get<double>())) {
        bad(key, "[[a, b, c], [d, e, f]] of finite numbers", v);
      }
      rows(r, c) = row[c].get<double>();
    }
  }
  return Affine2::from_rows(rows);
}

// Larger than any canvas the pixel limit allows, small enough for int arithmetic.
constexpr long long kMaxShift = 1LL << 30;

}  // namespace

TransformRecord make_record(const OrbitSpec& spec, const Canvas& canvas, int element) {
  const ElementGeometry geometry = element_geometry(spec, canvas, element);
  TransformRecord record;
  record.spec = spec;
  record.element = element;
  record.input_size = canvas.input;
  record.shift = canvas.shift;
  record.canonical_size = geometry.size;
  record.exact = geometry.exact;
  record.to_canonical = geometry.to_element;
  record.from_canonical = geometry.to_element.inverse();
  return record;
}

TransformRecord make_record(const OrbitSpec& spec, cv::Size input, int element) {
  return make_record(spec, make_canvas(input, spec.canvas), element);
}

json to_json(const TransformRecord& r) {
  const Group& g = r.spec.group;
  json j = json::object();
  j["group"] = g.name();
  j["element"] = r.element;
  j["g_est"] = r.g_est();
  j["angle"] = g.angle(r.element);
  j["angle_deg"] = 360.0 * g.element(r.element).rotation / g.rotations();
  j["mirror"] = g.element(r.element).mirror;
  j["input_size"] = size_json(r.input_size);
  j["canonical_size"] = size_json(r.canonical_size);
  j["canvas"] = to_string(r.spec.canvas);
  j["fill"] = r.spec.fill;
  j["interpolation"] = to_string(r.spec.interpolation);
  j["disk_mask"] = r.spec.disk_mask;
  j["exact"] = r.exact;
  j["to_canonical"] = matrix_json(r.to_canonical);
  j["from_canonical"] = matrix_json(r.from_canonical);
  j["scorer"] = r.scorer;
  j["scores"] = r.scores;
  j["margin"] = r.margin ? json(*r.margin) : json(nullptr);
  j["ambiguous"] = r.ambiguous;
  j["tie_tolerance"] = r.tie_tolerance;
  if (r.spec.translation != Translation::none || r.shift != cv::Point(0, 0)) {
    j["translation"] = to_string(r.spec.translation);
    j["shift"] = json::array({r.shift.x, r.shift.y});
  }
  for (const auto& [key, value] : r.extra.items()) {
    if (!j.contains(key))
      j[key] = value;
  }
  return j;
}

TransformRecord record_from_json(const json& j) {
  if (!j.is_object())
    throw Error("a transform record must be a JSON object, not " + j.dump());
  TransformRecord r;
  r.spec.group = Group::parse(text(j, "group"));
  const json& element = require(j, "element");
  if (!element.is_number_integer() || element.get<long long>() < 0 ||
      element.get<long long>() >= r.spec.group.order()) {
    bad("element",
        "an index of " + r.spec.group.name() + " (0 to " +
            std::to_string(r.spec.group.order() - 1) + ")",
        element);
  }
  r.element = element.get<int>();
  r.spec.canvas = parse_canvas_policy(text(j, "canvas"));
  r.spec.fill = number(j, "fill");
  r.spec.interpolation = j.contains("interpolation") ? parse_interpolation(text(j, "interpolation"))
                                                     : Interpolation::bilinear;
  r.spec.disk_mask = j.contains("disk_mask") ? boolean(j, "disk_mask") : false;
  r.input_size = size_of(j, "input_size");
  if (j.contains("translation"))
    r.spec.translation = parse_translation(text(j, "translation"));
  if (j.contains("shift")) {
    const json& v = j["shift"];
    const bool valid = v.is_array() && v.size() == 2 && v[0].is_number_integer() &&
                       v[1].is_number_integer() && std::abs(v[0].get<long long>()) <= kMaxShift &&
                       std::abs(v[1].get<long long>()) <= kMaxShift;
    if (!valid)
      bad("shift", "[dx, dy] of integers", v);
    r.shift = {v[0].get<int>(), v[1].get<int>()};
  }
  r.canonical_size = size_of(j, "canonical_size");
  r.exact = boolean(j, "exact");
  r.to_canonical = matrix_of(j, "to_canonical");
  r.from_canonical = matrix_of(j, "from_canonical");
  const double mismatch = (r.to_canonical * r.from_canonical).distance(Affine2());
  if (mismatch > 1e-6) {
    throw Error(
        "the transform record's \"from_canonical\" is not the inverse of \"to_canonical\""
        " (off by " +
        std::to_string(mismatch) + ")");
  }
  // Optional keys may be absent, but a present one of the wrong type is refused, never ignored.
  if (j.contains("scorer"))
    r.scorer = text(j, "scorer");
  if (j.contains("scores")) {
    const json& s = j["scores"];
    if (!s.is_array())
      bad("scores", "an array of numbers", s);
    for (const auto& v : s) {
      if (!v.is_number())
        bad("scores", "an array of numbers", s);
      r.scores.push_back(v.get<double>());
    }
  }
  if (j.contains("margin") && !j["margin"].is_null())
    r.margin = number(j, "margin");
  if (j.contains("ambiguous"))
    r.ambiguous = boolean(j, "ambiguous");
  if (j.contains("tie_tolerance"))
    r.tie_tolerance = number(j, "tie_tolerance");
  if (j.contains("g_est") && j["g_est"] != r.g_est()) {
    bad("g_est",
        "the inverse of element " + std::to_string(r.element) + ", " + std::to_string(r.g_est()),
        j["g_est"]);
  }
  if (j.contains("mirror") && j["mirror"] != r.spec.group.element(r.element).mirror) {
    bad("mirror", "what element " + std::to_string(r.element) + " says", j["mirror"]);
  }
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (const char* k : kKnownKeys)
      known = known || key == k;
    if (!known)
      r.extra[key] = value;
  }
  return r;
}

json parse_json(const std::string& text, const std::string& source) {
  return parse_json_document(text, source);
}

TransformRecord read_record_file(const std::string& path) {
  const std::string name = path == "-" ? "the transform on standard input" : quote(path);
  std::string content;
  if (path == "-") {
    content = read_json_text(std::cin, name);
  } else {
    std::ifstream in(path, std::ios::binary);
    if (!in)
      throw Error("cannot open transform " + quote(path) + ": " + std::strerror(errno));
    content = read_json_text(in, name);
  }
  try {
    return record_from_json(parse_json(content, name));
  } catch (const UsageError& e) {
    throw Error(name + ": " + e.what());
  } catch (const Error& e) {
    if (std::string(e.what()).rfind(name, 0) == 0)
      throw;
    throw Error(name + ": " + e.what());
  }
}

Canvas record_canvas(const TransformRecord& record) {
  return make_canvas(record.input_size, record.spec.canvas).shifted(record.shift);
}

void check_fits(const TransformRecord& record, cv::Size size, const std::string& what) {
  if (record.input_size != size) {
    throw Error("the transform was made for a " + std::to_string(record.input_size.width) + "x" +
                std::to_string(record.input_size.height) + " image, but " + what + " is " +
                std::to_string(size.width) + "x" + std::to_string(size.height));
  }
}

}  // namespace eq
