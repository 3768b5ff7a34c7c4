#include "eq/score/fitted.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/io/atomic_file.hpp"
#include "eq/json_limits.hpp"
#include "eq/record.hpp"

namespace eq {
namespace {

using json = nlohmann::json;

constexpr std::size_t kMaxModelBytes = kMaxJsonBytes;

const json& member(const json& object, const char* key, const std::string& source) {
  const auto it = object.find(key);
  if (it == object.end())
    throw Error(source + " has no \"" + key + "\"");
  return *it;
}

int integer_member(const json& object, const char* key, const std::string& source) {
  const json& value = member(object, key, source);
  if (!value.is_number_integer() || value.get<long long>() < 0 ||
      value.get<long long>() > 1000000) {
    throw Error(source + ": \"" + key + "\" must be a small non-negative integer, not " +
                value.dump());
  }
  return value.get<int>();
}

void check_keys(const json& object, const std::vector<std::string>& known,
                const std::string& source) {
  for (const auto& [key, value] : object.items()) {
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      throw Error(source + " has an unknown key \"" + key + "\"" + did_you_mean(key, known));
    }
  }
}

}  // namespace

json to_json(const FittedModel& model) {
  json weights = json::array();
  for (Eigen::Index i = 0; i < model.weights.size(); ++i)
    weights.push_back(model.weights[i]);
  return {{"format", FittedModel::kFormat},
          {"version", FittedModel::kVersion},
          {"group", model.group.name()},
          {"features", to_json(model.features)},
          {"weights", weights},
          {"training", model.training}};
}

FittedModel model_from_json(const json& doc, const std::string& source) {
  if (!doc.is_object())
    throw Error(source + " is not a JSON object");
  check_keys(doc, {"format", "version", "group", "features", "weights", "training"}, source);
  const json& format = member(doc, "format", source);
  if (format != FittedModel::kFormat) {
    throw Error(source + " is not a fitted scorer model: \"format\" is " + format.dump() +
                ", not \"" + FittedModel::kFormat + "\"");
  }
  const json& version = member(doc, "version", source);
  if (version != FittedModel::kVersion) {
    throw Error(source + " has model version " + version.dump() + "; this eq-tools reads version " +
                std::to_string(FittedModel::kVersion));
  }
  FittedModel model;
  const json& group = member(doc, "group", source);
  if (!group.is_string())
    throw Error(source + ": \"group\" must be a string such as \"C4\", not " + group.dump());
  try {
    model.group = Group::parse(group.get<std::string>());
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
  const json& features = member(doc, "features", source);
  if (!features.is_object())
    throw Error(source + ": \"features\" must be an object, not " + features.dump());
  const std::string features_source = source + " \"features\"";
  check_keys(features, {"thumbnail", "cells", "orientations"}, features_source);
  model.features.thumbnail = integer_member(features, "thumbnail", features_source);
  model.features.cells = integer_member(features, "cells", features_source);
  model.features.orientations = integer_member(features, "orientations", features_source);
  try {
    model.features.validate();
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
  const json& weights = member(doc, "weights", source);
  if (!weights.is_array())
    throw Error(source + ": \"weights\" must be an array of numbers");
  const int dimension = model.features.dimension();
  if (static_cast<long long>(weights.size()) != dimension) {
    throw Error(source + " has " + std::to_string(weights.size()) +
                " weights, but its features have " + std::to_string(dimension) + " values");
  }
  model.weights.resize(dimension);
  for (int i = 0; i < dimension; ++i) {
    const json& w = weights[static_cast<std::size_t>(i)];
    if (!w.is_number() || !std::isfinite(w.get<double>())) {
      throw Error(source + ": weight " + std::to_string(i) +
                  " is not a finite number: " + w.dump());
    }
    model.weights[i] = w.get<double>();
  }
  const json& training = member(doc, "training", source);
  if (!training.is_object())
    throw Error(source + ": \"training\" must be an object, not " + training.dump());
  model.training = training;
  return model;
}

FittedModel read_fitted_model(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error("cannot open the model " + quote(path) + ": " + std::strerror(errno));
  std::string text;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxModelBytes)
      throw Error("the model " + quote(path) + " is larger than 64 MiB");
  }
  if (in.bad())
    throw Error("cannot read the model " + quote(path) + ": " + std::strerror(errno));
  const std::string source = "the model " + quote(path);
  return model_from_json(parse_json(text, source), source);
}

void write_fitted_model(const FittedModel& model, const std::string& path) {
  io::AtomicFile file(path);
  file.write(to_json(model).dump() + "\n");
  file.commit();
}

FittedScorer::FittedScorer(FittedModel model, std::string name)
    : m_model(std::move(model)), m_name(std::move(name)) {}

std::vector<double> FittedScorer::score(const Orbit& orbit) {
  const Eigen::VectorXd scores = orbit_features(orbit, m_model.features) * m_model.weights;
  return {scores.data(), scores.data() + scores.size()};
}

}  // namespace eq
