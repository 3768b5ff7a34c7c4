#include "eq/action/schema.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "eq/action/shorthand.hpp"
#include "eq/diagnostics.hpp"
#include "eq/error.hpp"

namespace eq::action {
namespace {

using Slice = Schema::Slice;

std::string slice_text(const Slice& s) {
  return "[" + std::to_string(s.begin) + ", " + std::to_string(s.end) + "]";
}

Schema::Field parse_field(const Json& description, const std::string& where) {
  if (!description.is_object()) {
    throw Error(where + " must be an object {\"path\": POINTER, \"type\": TYPE, ...}, not " +
                show(description));
  }
  Attributes attributes(description, where);
  Schema::Field field;
  const auto path = attributes.text("path");
  if (!path) {
    throw Error(where + " has no \"path\"");
  }
  try {
    field.pointer = Pointer::parse(*path);
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  const auto type = attributes.text("type");
  if (!type) {
    throw Error(where + " has no \"type\"");
  }
  const FieldTypeInfo& info = find_field_type(*type, where);
  field.type = info.name;
  if (attributes.has("optional")) {
    const Json* optional = attributes.find("optional");
    if (!optional->is_boolean()) {
      attributes.bad("optional", "true or false");
    }
    field.optional = optional->get<bool>();
  }
  if (const auto range = attributes.index_range("slice")) {
    field.slice = Slice{range->first, range->second};
  }
  field.behaviour = info.parse(attributes);
  const auto components = static_cast<std::size_t>(field.behaviour->components());
  if (field.slice && components > 0 && field.slice->end - field.slice->begin != components) {
    attributes.bad("slice", "[begin, begin + " + std::to_string(components) + "] (a " + info.name +
                                " has " + std::to_string(components) +
                                (components == 1 ? " component)" : " components)"));
  }
  std::vector<std::string> known = {"path", "type", "slice", "optional"};
  known.insert(known.end(), info.attributes.begin(), info.attributes.end());
  attributes.check_all_read(info.name, known);
  return field;
}

// The value a field maps at one concrete place: the whole slot, or the slice's components.
Json read_value(const Json& slot, const Schema::Field& field, const Pointer& at) {
  if (!field.slice) {
    return slot;
  }
  const Slice& s = *field.slice;
  if (!slot.is_array() || slot.size() < s.end) {
    throw Error(at.to_string() + " must be an array of at least " + std::to_string(s.end) +
                " components (\"slice\": " + slice_text(s) + "), not " + show(slot));
  }
  if (s.end - s.begin == 1) {
    return slot[s.begin];
  }
  Json value = Json::array();
  for (std::size_t i = s.begin; i < s.end; ++i) {
    value.push_back(slot[i]);
  }
  return value;
}

void write_value(Json& slot, const Schema::Field& field, Json value) {
  if (!field.slice) {
    slot = std::move(value);
  } else if (field.slice->end - field.slice->begin == 1) {
    slot[field.slice->begin] = std::move(value);
  } else {
    for (std::size_t i = field.slice->begin; i < field.slice->end; ++i) {
      slot[i] = value[i - field.slice->begin];
    }
  }
}

// The values already mapped in one action, so that no value is mapped twice.
class Claims {
 public:
  void claim(const Pointer& at, const std::optional<Slice>& slice, const std::string& label) {
    const std::string key = at.to_string();
    Pointer above;
    for (const auto& token : at.tokens()) {
      if (auto it = m_claims.find(above.to_string()); it != m_claims.end()) {
        conflict(it->second.front().label, label);
      }
      above = above.child(token.text);
    }
    if (auto it = m_claims.lower_bound(key + "/");
        it != m_claims.end() && it->first.compare(0, key.size() + 1, key + "/") == 0) {
      conflict(it->second.front().label, label);
    }
    auto& claims = m_claims[key];
    for (const auto& other : claims) {
      if (!slice || !other.slice ||
          (slice->begin < other.slice->end && other.slice->begin < slice->end)) {
        conflict(other.label, label);
      }
    }
    claims.push_back({slice, label});
  }

 private:
  struct Claim {
    std::optional<Slice> slice;
    std::string label;
  };

  [[noreturn]] static void conflict(const std::string& first, const std::string& second) {
    throw Error("two fields of the schema name the same value, " + first + " and " + second +
                "; it would be mapped twice");
  }

  std::map<std::string, std::vector<Claim>> m_claims;
};

}  // namespace

std::string Schema::Field::label(const Pointer& concrete) const {
  std::string text = concrete.to_string();
  if (slice) {
    text += "[" + std::to_string(slice->begin) + ":" + std::to_string(slice->end) + "]";
  }
  return text.empty() ? "the action" : text;
}

Schema Schema::from_json(const Json& schema, const std::string& source, const std::string& folder) {
  if (!schema.is_object()) {
    throw Error(source + " must be a JSON object {\"fields\": [...]}, not " + show(schema));
  }
  for (const auto& [key, value] : schema.items()) {
    const std::vector<std::string> keys = {"fields", "name", "description", "calibration",
                                           "normalization"};
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
      throw Error(source + " has an unknown key \"" + key + "\"" + did_you_mean(key, keys));
    }
    if ((key == "name" || key == "description") && !value.is_string()) {
      throw Error(source + "'s \"" + key + "\" must be a string, not " + show(value));
    }
  }
  auto fields = schema.find("fields");
  if (fields == schema.end()) {
    throw Error(source + " has no \"fields\"");
  }
  if (!fields->is_array()) {
    throw Error(source + "'s \"fields\" must be an array, not " + show(*fields));
  }
  Schema out;
  for (std::size_t i = 0; i < fields->size(); ++i) {
    const Json& description = (*fields)[i];
    std::string where = source + " field " + std::to_string(i + 1);
    if (description.is_object() && description.contains("path") &&
        description["path"].is_string()) {
      where += " (" +
               (description["path"].get<std::string>().empty()
                    ? std::string("\"\"")
                    : description["path"].get<std::string>()) +
               ")";
    }
    out.m_fields.push_back(parse_field(description, where));
  }
  if (auto calibration = schema.find("calibration"); calibration != schema.end()) {
    out.m_calibration = Calibration::from_json(*calibration, source + "'s \"calibration\"");
  }
  if (auto normalization = schema.find("normalization"); normalization != schema.end()) {
    if (!normalization->is_array()) {
      throw Error(source + "'s \"normalization\" must be an array, not " + show(*normalization));
    }
    for (std::size_t i = 0; i < normalization->size(); ++i) {
      out.m_normalizations.push_back(Normalization::from_json(
          (*normalization)[i], source + " normalization " + std::to_string(i + 1), folder));
    }
  }
  return out;
}

Schema Schema::from_argument(const std::string& argument) {
  const auto first = argument.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && argument[first] == '{') {
    return from_json(parse_document(argument, "the inline schema"), "the inline schema");
  }
  std::ifstream in(argument, std::ios::binary);
  if (!in) {
    throw Error("cannot open the schema " + quote(argument) + ": " + std::strerror(errno));
  }
  const std::string text(std::istreambuf_iterator<char>(in), {});
  if (in.bad()) {
    throw Error("reading the schema " + quote(argument) + " failed");
  }
  const std::string source = "the schema " + quote(argument);
  return from_json(parse_document(text, source), source,
                   std::filesystem::path(argument).parent_path().string());
}

Schema Schema::from_shorthands(const std::vector<std::string>& shorthands) {
  Schema out;
  for (const auto& shorthand : shorthands) {
    out.m_fields.push_back(
        parse_field(parse_shorthand(shorthand), "the field " + quote(shorthand)));
  }
  return out;
}

void Schema::append(const Schema& other) {
  m_fields.insert(m_fields.end(), other.m_fields.begin(), other.m_fields.end());
  m_normalizations.insert(m_normalizations.end(), other.m_normalizations.begin(),
                          other.m_normalizations.end());
  if (other.m_calibration) {
    if (m_calibration) {
      throw Error("two calibrations (a preset's and a schema's): give one");
    }
    m_calibration = other.m_calibration;
  }
}

bool Schema::needs_bounds() const {
  return std::any_of(m_normalizations.begin(), m_normalizations.end(),
                     [](const Normalization& n) { return n.needs_bounds(); });
}

bool Schema::needs_world() const {
  return std::any_of(m_fields.begin(), m_fields.end(),
                     [](const Field& f) { return f.behaviour->needs_world(); });
}

void Schema::set_bounds(const Bounds& bounds, const std::string& source) {
  for (auto& n : m_normalizations) {
    if (n.needs_bounds()) {
      n.set_bounds(bounds, source);
    }
  }
}

Json Schema::apply(const Json& action, const FrameMap& map) const {
  ApplyReport report;
  return apply(action, map, report);
}

Json Schema::apply(const Json& action, const FrameMap& map, ApplyReport& report) const {
  Json plain = action;
  for (const auto& n : m_normalizations) {
    n.unnormalize(plain);
  }
  Json out = plain;
  Claims claims;
  for (const auto& field : m_fields) {
    std::vector<Pointer> places;
    try {
      places = field.pointer.expand(plain);
    } catch (const Error&) {
      if (!field.optional) {
        throw;
      }
    }
    // Read from the action as given (so messages show its values), write into the copy.
    for (const Pointer& at : places) {
      const std::string label = field.label(at);
      claims.claim(at, field.slice, label);
      const Json value = read_value(at.get(plain), field, at);
      write_value(at.get(out), field, field.behaviour->apply(value, map, label));
    }
  }
  for (const auto& n : m_normalizations) {
    n.normalize(out, report.out_of_bounds);
  }
  return out;
}

std::vector<FieldDistance> Schema::compare(const Json& normalised_a, const Json& normalised_b,
                                           const Comparison& how) const {
  // Distances are of the actions as executed: un-normalised (when the bounds are known).
  Json a = normalised_a;
  Json b = normalised_b;
  if (!needs_bounds()) {
    for (const auto& n : m_normalizations) {
      n.unnormalize(a);
      n.unnormalize(b);
    }
  }
  std::vector<FieldDistance> out;
  for (const auto& field : m_fields) {
    if (field.optional) {
      try {
        field.pointer.expand(a);
        field.pointer.expand(b);
      } catch (const Error&) {
        continue;  // absent from one of them: nothing to compare
      }
    }
    const auto in_a = field.pointer.expand(a, "the first action");
    const auto in_b = field.pointer.expand(b, "the second action");
    for (const Pointer& at : in_a) {
      const std::string label = field.label(at);
      const Json va = read_value(at.get(a, "the first action"), field, at);
      const Json vb = read_value(at.get(b, "the second action"), field, at);
      for (const Measure& m : field.behaviour->measure(va, vb, label, how)) {
        out.push_back({label, m.part, field.type, m.unit, m.distance});
      }
    }
    if (in_b.size() != in_a.size()) {
      for (const Pointer& at : in_b) {
        at.get(a, "the first action");  // throws for the first one a lacks
      }
    }
  }
  return out;
}

Json Schema::to_json() const {
  Json fields = Json::array();
  for (const auto& field : m_fields) {
    Json description = Json::object();
    description["path"] = field.pointer.to_string();
    description["type"] = field.type;
    if (field.slice) {
      description["slice"] = Json::array({field.slice->begin, field.slice->end});
    }
    if (field.optional) {
      description["optional"] = true;
    }
    field.behaviour->describe(description);
    fields.push_back(description);
  }
  Json out = Json{{"fields", fields}};
  if (m_calibration) {
    out["calibration"] = m_calibration->to_json();
  }
  if (!m_normalizations.empty()) {
    Json list = Json::array();
    for (const auto& n : m_normalizations) {
      list.push_back(n.to_json());
    }
    out["normalization"] = list;
  }
  return out;
}

}  // namespace eq::action
