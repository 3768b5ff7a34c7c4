#include "eq/action/normalization.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "eq/action/field_type.hpp"
#include "eq/diagnostics.hpp"
#include "eq/error.hpp"

namespace eq::action {
namespace {

std::vector<double> read_vector(const Json& value, const std::string& where) {
  std::vector<double> out;
  if (value.is_array()) {
    for (const auto& v : value) {
      if (!v.is_number() || !std::isfinite(v.get<double>())) {
        out.clear();
        break;
      }
      out.push_back(v.get<double>());
    }
  }
  if (out.empty()) {
    throw Error(where + " must be an array of finite numbers, not " + show(value));
  }
  return out;
}

std::vector<bool> read_mask(const Json& value, const std::string& where) {
  std::vector<bool> out;
  if (value.is_array()) {
    for (const auto& v : value) {
      if (!v.is_boolean()) {
        out.clear();
        break;
      }
      out.push_back(v.get<bool>());
    }
  }
  if (out.empty()) {
    throw Error(where + " must be an array of true and false, not " + show(value));
  }
  return out;
}

// {"q01", "q99"[, "mask"]} (or low/high, min/max) into bounds.
Bounds bounds_of(const Json& stats, const std::string& where) {
  const std::pair<const char*, const char*> names[] = {
      {"q01", "q99"}, {"low", "high"}, {"min", "max"}};
  for (const auto& [lo, hi] : names) {
    if (stats.contains(lo) && stats.contains(hi)) {
      Bounds b;
      b.low = read_vector(stats[lo], where + " \"" + lo + "\"");
      b.high = read_vector(stats[hi], where + " \"" + hi + "\"");
      if (stats.contains("mask")) {
        b.mask = read_mask(stats["mask"], where + " \"mask\"");
      }
      if (b.low.size() != b.high.size() || (!b.mask.empty() && b.mask.size() != b.low.size())) {
        throw Error(where + ": the bounds and the mask differ in length");
      }
      return b;
    }
  }
  throw Error(where + " holds no \"q01\" and \"q99\" (or \"low\" and \"high\")");
}

}  // namespace

Bounds read_bounds_file(const std::string& path, const std::string& key) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error("cannot open the bounds " + quote(path) + ": " + std::strerror(errno));
  }
  const std::string text(std::istreambuf_iterator<char>(in), {});
  const std::string where = "the bounds " + quote(path);
  Json stats = parse_document(text, where);
  if (!stats.is_object()) {
    throw Error(where + " must be a JSON object, not " + show(stats));
  }
  if (!key.empty()) {
    if (!stats.contains(key)) {
      std::vector<std::string> keys;
      for (const auto& [k, v] : stats.items()) {
        keys.push_back(k);
      }
      throw Error(where + " has no data set " + quote(key) + did_you_mean(key, keys));
    }
    stats = stats[key];
  } else if (!stats.contains("action") && !stats.contains("q01") && !stats.contains("low") &&
             !stats.contains("min")) {
    std::string keys;
    for (const auto& [k, v] : stats.items()) {
      keys += (keys.empty() ? "" : ", ") + k;
    }
    if (stats.size() != 1) {
      throw Error(where + " holds the statistics of " + std::to_string(stats.size()) +
                  " data sets (" + keys + "); name one with --bounds-key");
    }
    stats = stats.begin().value();
  }
  if (stats.is_object() && stats.contains("action")) {
    stats = stats["action"];
  }
  if (!stats.is_object()) {
    throw Error(where + " holds no action statistics");
  }
  return bounds_of(stats, where);
}

Normalization Normalization::from_json(const Json& entry, const std::string& where,
                                       const std::string& folder) {
  if (!entry.is_object() || !entry.contains("path") || !entry["path"].is_string()) {
    throw Error(where +
                " must be an object {\"path\": POINTER, \"low\": [...], \"high\": [...]}, "
                "not " +
                show(entry));
  }
  const std::vector<std::string> keys = {"path", "low", "high", "file", "key", "mask", "epsilon"};
  for (const auto& [k, v] : entry.items()) {
    bool known = false;
    for (const auto& name : keys) {
      known = known || name == k;
    }
    if (!known) {
      throw Error(where + " has an unknown member \"" + k + "\"" + did_you_mean(k, keys));
    }
  }
  Normalization out;
  out.m_where = where;
  try {
    out.m_pointer = Pointer::parse(entry["path"].get<std::string>());
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  if (entry.contains("epsilon")) {
    if (!entry["epsilon"].is_number() || !(entry["epsilon"].get<double>() >= 0)) {
      throw Error(where + ": \"epsilon\" must be a number >= 0, not " + show(entry["epsilon"]));
    }
    out.m_epsilon = entry["epsilon"].get<double>();
  }
  if (entry.contains("mask")) {
    out.m_mask = read_mask(entry["mask"], where + ": \"mask\"");
  }
  if (entry.contains("low") || entry.contains("high")) {
    if (entry.contains("file")) {
      throw Error(where + " gives both \"low\"/\"high\" and \"file\"");
    }
    Json stats = Json::object();
    stats["low"] = entry.value("low", Json());
    stats["high"] = entry.value("high", Json());
    out.set_bounds(bounds_of(stats, where), where);
  } else if (entry.contains("file")) {
    if (!entry["file"].is_string()) {
      throw Error(where + ": \"file\" must be a path, not " + show(entry["file"]));
    }
    std::filesystem::path file(entry["file"].get<std::string>());
    if (file.is_relative() && !folder.empty()) {
      file = std::filesystem::path(folder) / file;
    }
    std::string key;
    if (entry.contains("key")) {
      if (!entry["key"].is_string()) {
        throw Error(where + ": \"key\" must be a string, not " + show(entry["key"]));
      }
      key = entry["key"].get<std::string>();
    }
    out.set_bounds(read_bounds_file(file.string(), key), where);
  }
  return out;
}

void Normalization::set_bounds(Bounds bounds, const std::string& source) {
  if (!m_mask.empty()) {
    if (m_mask.size() != bounds.low.size()) {
      throw Error(source + ": the bounds have " + std::to_string(bounds.low.size()) +
                  " components but the mask of " + m_where + " has " +
                  std::to_string(m_mask.size()));
    }
    bounds.mask = m_mask;
  }
  for (std::size_t i = 0; i < bounds.low.size(); ++i) {
    if (!(bounds.low[i] <= bounds.high[i])) {
      throw Error(source + ": component " + std::to_string(i) + " has low " +
                  show(Json(bounds.low[i])) + " above high " + show(Json(bounds.high[i])));
    }
  }
  m_bounds = std::move(bounds);
}

void Normalization::check(const Json& vector, const Pointer& at) const {
  const std::size_t n = m_bounds->low.size();
  bool good = vector.is_array() && vector.size() == n;
  for (std::size_t i = 0; good && i < n; ++i) {
    good = vector[i].is_number();
  }
  if (!good) {
    throw Error(at.to_string() + " must be " + std::to_string(n) +
                " normalised numbers (the bounds' length), not " + show(vector));
  }
}

void Normalization::unnormalize(Json& action) const {
  if (!m_bounds) {
    throw Error(m_where + " has no bounds: give them with --bounds FILE");
  }
  const Bounds& b = *m_bounds;
  for (const Pointer& at : m_pointer.expand(action)) {
    Json& v = at.get(action);
    check(v, at);
    for (std::size_t i = 0; i < b.low.size(); ++i) {
      if (b.mask.empty() || b.mask[i]) {
        const double n = v[i].get<double>();
        v[i] = 0.5 * (n + 1.0) * (b.high[i] - b.low[i] + m_epsilon) + b.low[i];
      }
    }
  }
}

void Normalization::normalize(Json& action, std::vector<OutOfBounds>& out_of_bounds) const {
  const Bounds& b = *m_bounds;
  for (const Pointer& at : m_pointer.expand(action)) {
    Json& v = at.get(action);
    for (std::size_t i = 0; i < b.low.size(); ++i) {
      if (b.mask.empty() || b.mask[i]) {
        const double n =
            2.0 * (v[i].get<double>() - b.low[i]) / (b.high[i] - b.low[i] + m_epsilon) - 1.0;
        v[i] = float_json(n);
        if (std::abs(n) > 1.0 + 1e-9) {
          out_of_bounds.push_back({at.to_string() + "/" + std::to_string(i), n});
        }
      }
    }
  }
}

Json Normalization::to_json() const {
  Json out = Json::object();
  out["path"] = m_pointer.to_string();
  if (m_bounds) {
    out["low"] = m_bounds->low;
    out["high"] = m_bounds->high;
    if (!m_bounds->mask.empty()) {
      out["mask"] = m_bounds->mask;
    }
  } else if (!m_mask.empty()) {
    out["mask"] = m_mask;
  }
  out["epsilon"] = m_epsilon;
  return out;
}

}  // namespace eq::action
