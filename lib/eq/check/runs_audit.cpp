#include "eq/check/runs_audit.hpp"

#include <filesystem>
#include <map>
#include <optional>

#include "eq/action/calibration.hpp"
#include "eq/check/inputs.hpp"
#include "eq/check/pipeline.hpp"
#include "eq/error.hpp"
#include "eq/jsonl.hpp"
#include "eq/record.hpp"

namespace eq::check {
namespace {

using nlohmann::json;

// Thrown inside the audit of one record when it cannot be checked; caught per record.
struct Unreadable {
  std::string message;
};

json size_json(cv::Size s) {
  return json::array({s.width, s.height});
}

json rows_json(const Affine2& a) {
  const Eigen::Matrix<double, 2, 3> r = a.rows();
  // + 0.0: a -0.0 entry (a quarter turn's cosine) is written 0.0.
  return json::array({json::array({r(0, 0) + 0.0, r(0, 1) + 0.0, r(0, 2) + 0.0}),
                      json::array({r(1, 0) + 0.0, r(1, 1) + 0.0, r(1, 2) + 0.0})});
}

// Rounds every floating-point number in `value` to single precision (and back to double).
void round_to_float32(action::Json& value) {
  if (value.is_number_float()) {
    value = static_cast<double>(static_cast<float>(value.get<double>()));
  } else if (value.is_structured()) {
    for (auto& element : value)
      round_to_float32(element);
  }
}

// The record's "executed_float32" (RUN LOGS): JSON Pointers into executed_action of the values
// sent in single precision, each checked to name one.
std::vector<action::Json::json_pointer> float32_pointers(const json& record,
                                                         const action::Json& executed) {
  std::vector<action::Json::json_pointer> out;
  const auto it = record.find("executed_float32");
  if (it == record.end())
    return out;
  if (!it->is_array())
    throw Unreadable{"its \"executed_float32\" must be an array of JSON Pointers, not " +
                     it->dump()};
  for (const auto& text : *it) {
    if (!text.is_string())
      throw Unreadable{"its \"executed_float32\" must hold JSON Pointers, not " + text.dump()};
    try {
      out.emplace_back(text.get<std::string>());
    } catch (const nlohmann::json::exception&) {
      throw Unreadable{"its \"executed_float32\" holds " + text.dump() +
                       ", which is not a JSON Pointer"};
    }
    if (!executed.contains(out.back()))
      throw Unreadable{"its \"executed_float32\" names " + text.dump() +
                       ", which its \"executed_action\" has not"};
  }
  return out;
}

const json& member(const json& record, const char* key) {
  auto it = record.find(key);
  if (it == record.end())
    throw Unreadable{std::string("the record has no \"") + key + "\""};
  return *it;
}

class RecordChecker {
 public:
  RecordChecker(const std::string& log_path, const RunsAuditOptions& options,
                const action::Schema& schema, Scorer& scorer, std::vector<FieldStatistics>& fields,
                std::map<std::string, std::size_t>& index)
      : m_log(log_path),
        m_options(options),
        m_schema(schema),
        m_scorer(scorer),
        m_fields(fields),
        m_index(index) {}

  void check(const json& record, RunRecord& out) {
    if (!record.is_object())
      throw Unreadable{"the record is not a JSON object but " + std::string(record.type_name())};
    const json& observation = member(record, "observation");
    if (!observation.is_string() || observation.get<std::string>().empty())
      throw Unreadable{"the record's \"observation\" must be an image path, not " +
                       observation.dump()};
    out.observation = observation.get<std::string>();
    if (record.contains("instruction")) {
      if (!record["instruction"].is_string())
        throw Unreadable{"the record's \"instruction\" must be a string, not " +
                         record["instruction"].dump()};
      out.instruction = record["instruction"].get<std::string>();
    }
    const TransformRecord transform = read_transform(record);
    out.element = transform.element;
    const action::Json canonical = action::Json(member(record, "canonical_action"));
    const action::Json executed = action::Json(member(record, "executed_action"));

    cv::Mat image;
    try {
      image =
          read_image(resolve_record_path(out.observation, m_log, m_options.root), m_options.limits);
    } catch (const Error& e) {
      throw Unreadable{std::string("cannot read the observation: ") + e.what()};
    }
    check_action(canonical, executed, float32_pointers(record, executed), transform, out);
    check_transform(image, transform, out);
  }

 private:
  TransformRecord read_transform(const json& record) {
    const char* key = !record.contains("transform") && record.contains("eq") ? "eq" : "transform";
    const json& value = member(record, key);
    try {
      if (value.is_string()) {
        return read_record_file(
            resolve_record_path(value.get<std::string>(), m_log, m_options.root));
      }
      return record_from_json(value);
    } catch (const Error& e) {
      throw Unreadable{std::string("its \"") + key + "\": " + e.what()};
    }
  }

  // The folder relative paths of the log are taken against (resolve_record_path): --root, else
  // the log's folder; empty for the current folder.
  std::string record_folder() const {
    if (!m_options.root.empty())
      return m_options.root;
    return m_log == "-" ? std::string() : std::filesystem::path(m_log).parent_path().string();
  }

  FieldStatistics& field(const action::FieldDistance& d) {
    auto [it, added] = m_index.try_emplace(d.label(), m_fields.size());
    if (added)
      m_fields.emplace_back(d.path, d.part, d.type, d.unit);
    return m_fields[it->second];
  }

  void check_action(const action::Json& canonical, const action::Json& executed,
                    const std::vector<action::Json::json_pointer>& sent_as_float32,
                    const TransformRecord& transform, RunRecord& out) {
    action::Json expected;
    std::vector<action::FieldDistance> distances;
    try {
      action::FrameMap map = action::frame_map_for(transform, false, m_schema.calibration());
      map.map_files = false;
      map.map_root = record_folder();
      expected = m_schema.apply(canonical, map);
    } catch (const Error& e) {
      throw Unreadable{std::string("its \"canonical_action\": ") + e.what()};
    }
    // Values the wrapper sent in single precision are expected in it.
    for (const auto& pointer : sent_as_float32) {
      if (expected.contains(pointer))
        round_to_float32(expected[pointer]);
    }
    try {
      distances = m_schema.compare(executed, expected,
                                   action::Comparison{transform.exact, nullptr, record_folder()});
    } catch (const Error& e) {
      throw Unreadable{std::string("its \"executed_action\": ") + e.what()};
    }
    for (const auto& d : distances) {
      const double tolerance = tolerance_for(d.unit, m_options.tolerances, transform.exact);
      const CaseRef where{"line " + std::to_string(out.line), transform.element};
      FieldStatistics& stats = field(d);
      if (stats.add(d.distance, tolerance, where))
        stats.set_worst_detail({{"expected", expected}, {"found", executed}});
      if (!within(d.distance, tolerance)) {
        out.problems.push_back(
            {"action", d.label(), "the executed action is not the canonical action mapped back",
             field_value(executed, d.path), field_value(expected, d.path), d.distance});
      }
    }
  }

  void mismatch(RunRecord& out, const std::string& key, json recorded, json recomputed,
                double distance = 0.0) {
    out.problems.push_back({"transform", key,
                            "re-canonicalizing the observation gives another transform",
                            std::move(recorded), std::move(recomputed), distance});
  }

  void check_transform(const cv::Mat& image, const TransformRecord& recorded, RunRecord& out) {
    if (recorded.input_size != image.size()) {
      mismatch(out, "input_size", size_json(recorded.input_size), size_json(image.size()));
      return;  // the record does not fit this observation: nothing else is comparable
    }
    const Canonicalized again =
        canonicalize_image(image, m_options.spec, m_scorer, m_options.tie_tolerance);
    const TransformRecord& fresh = again.record;
    if (recorded.spec.group != fresh.spec.group)
      mismatch(out, "group", recorded.spec.group.name(), fresh.spec.group.name());
    if (recorded.element != fresh.element)
      mismatch(out, "element", recorded.element, fresh.element);
    if (recorded.canonical_size != fresh.canonical_size)
      mismatch(out, "canonical_size", size_json(recorded.canonical_size),
               size_json(fresh.canonical_size));
    if (recorded.shift != fresh.shift)
      mismatch(out, "shift", json::array({recorded.shift.x, recorded.shift.y}),
               json::array({fresh.shift.x, fresh.shift.y}));
    const double to = recorded.to_canonical.distance(fresh.to_canonical);
    if (!(to <= kMatrixTolerance))
      mismatch(out, "to_canonical", rows_json(recorded.to_canonical), rows_json(fresh.to_canonical),
               to);
    const double from = recorded.from_canonical.distance(fresh.from_canonical);
    if (!(from <= kMatrixTolerance))
      mismatch(out, "from_canonical", rows_json(recorded.from_canonical),
               rows_json(fresh.from_canonical), from);
  }

  const std::string& m_log;
  const RunsAuditOptions& m_options;
  const action::Schema& m_schema;
  Scorer& m_scorer;
  std::vector<FieldStatistics>& m_fields;
  std::map<std::string, std::size_t>& m_index;
};

}  // namespace

long RunsAudit::wrong() const {
  long n = 0;
  for (const auto& r : flagged)
    n += r.status == RunRecord::Status::wrong;
  return n;
}

long RunsAudit::unreadable() const {
  long n = 0;
  for (const auto& r : flagged)
    n += r.status == RunRecord::Status::unreadable;
  return n;
}

ExitStatus RunsAudit::status() const {
  if (unreadable() > 0)
    return kExitTrouble;
  return wrong() > 0 ? kExitViolation : kExitSuccess;
}

RunsAudit run_runs_audit(const std::string& path, const RunsAuditOptions& options,
                         const action::Schema& schema, Scorer& scorer) {
  if (schema.empty())
    throw UsageError(
        "the runs check needs an action schema: --preset NAME, -s SCHEMA or -f POINTER=TYPE");
  RunsAudit audit;
  audit.options = options;
  if (const action::Calibration* calibration = schema.calibration()) {
    audit.options.tolerances.world_per_pixel = calibration->pixel_size();
    audit.options.tolerances.world_approximation = calibration->approximation;
  }
  audit.scorer_name = scorer.name();
  std::map<std::string, std::size_t> index;
  RecordChecker checker(path, audit.options, schema, scorer, audit.fields, index);
  JsonLinesReader reader(path);
  audit.log = reader.name();
  for (;;) {
    RunRecord record;
    const long before = reader.line();
    std::optional<json> document;
    try {
      document = reader.next();
    } catch (const Error& e) {
      if (reader.line() == before)
        throw;  // a read error, not a bad line: the rest of the log is out of reach
      record.line = reader.line();
      record.status = RunRecord::Status::unreadable;
      // "'runs.jsonl' line 3 is not valid JSON: ..." -> "the line is not valid JSON: ...".
      std::string message = e.what();
      const std::string prefix = reader.name() + " line " + std::to_string(record.line);
      if (message.compare(0, prefix.size(), prefix) == 0)
        message = "the line" + message.substr(prefix.size());
      record.problems.push_back({"unreadable", "", message});
      ++audit.records;
      audit.flagged.push_back(std::move(record));
      continue;
    }
    if (!document)
      break;
    ++audit.records;
    record.line = reader.line();
    try {
      checker.check(*document, record);
    } catch (const Unreadable& u) {
      record.status = RunRecord::Status::unreadable;
      record.problems.push_back({"unreadable", "", u.message});
    }
    if (record.status == RunRecord::Status::ok && !record.problems.empty())
      record.status = RunRecord::Status::wrong;
    if (record.status == RunRecord::Status::ok) {
      ++audit.ok;
    } else {
      audit.flagged.push_back(std::move(record));
    }
  }
  return audit;
}

}  // namespace eq::check
