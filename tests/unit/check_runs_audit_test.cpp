#include "eq/check/runs_audit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eq/check/report.hpp"
#include "eq/error.hpp"
#include "eq/record.hpp"
#include "eq/score/moments.hpp"
#include "io_support.hpp"
#include "test_support.hpp"

namespace eq::check {
namespace {

using nlohmann::json;

// The executed action a correct wrapper sends: the canonical action mapped back through the
// record's from_canonical, computed here by hand from the record's JSON matrix (not through the
// action layer): the point by the 2x3 matrix, the angle by turning its direction (cos t, -sin t)
// with the linear part.
json executed_for(const json& canonical, const json& record) {
  const json& m = record["from_canonical"];
  const double x = canonical["pick"][0], y = canonical["pick"][1], t = canonical["angle"];
  auto at = [&](int r, int c) { return m[r][c].get<double>(); };
  const double dx = std::cos(t), dy = -std::sin(t);
  const double ex = at(0, 0) * dx + at(0, 1) * dy, ey = at(1, 0) * dx + at(1, 1) * dy;
  return {
      {"pick", {at(0, 0) * x + at(0, 1) * y + at(0, 2), at(1, 0) * x + at(1, 1) * y + at(1, 2)}},
      {"angle", std::atan2(-ey, ex)},
      {"gripper", canonical["gripper"]}};
}

// Writes run logs: observations as PNG files (through imgcodecs), records as JSON lines.
class LogWriter {
 public:
  LogWriter() : m_dir(iotest::temp_dir()) {
    std::filesystem::create_directories(m_dir + "/obs");
    std::filesystem::create_directories(m_dir + "/t");
  }
  const std::string& dir() const { return m_dir; }
  std::string log_path() const { return m_dir + "/runs.jsonl"; }

  // Saves `image` (RGB) as obs/NAME.png and returns its record's parts for a correct run.
  json good(const std::string& name, const cv::Mat& image, const OrbitSpec& spec, double t) {
    cv::Mat bgr;
    cv::cvtColor(image, bgr, image.channels() == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_RGB2BGR);
    cv::imwrite(m_dir + "/obs/" + name + ".png", bgr);
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    const json transform = to_json(test::canon(rgb, spec).record);
    const json canonical = {{"pick", {3.0 + t, 7.0}}, {"angle", t}, {"gripper", "close"}};
    return {{"observation", "obs/" + name + ".png"},
            {"transform", transform},
            {"canonical_action", canonical},
            {"executed_action", executed_for(canonical, transform)}};
  }
  void line(const std::string& text) { m_lines += text + "\n"; }
  void record(const json& r) { line(r.dump()); }
  void save() const { iotest::write_file(log_path(), m_lines); }

 private:
  std::string m_dir;
  std::string m_lines;
};

action::Schema pick_schema() {
  return action::Schema::from_shorthands(
      {"/pick=pixel_point", "/angle=planar_angle", "/gripper=invariant"});
}

RunsAuditOptions options_for(const OrbitSpec& spec) {
  RunsAuditOptions o;
  o.spec = spec;
  return o;
}

const RunRecord* flagged_at(const RunsAudit& audit, long line) {
  for (const auto& r : audit.flagged) {
    if (r.line == line)
      return &r;
  }
  return nullptr;
}

std::vector<std::string> problems_of(const RunRecord& r) {
  std::vector<std::string> out;
  for (const auto& p : r.problems)
    out.push_back(p.check + (p.what.empty() ? "" : " " + p.what));
  return out;
}

TEST(CheckRunsAudit, PinpointsExactlyTheCorruptedRecords) {
  const OrbitSpec spec = test::make_spec("D4");
  LogWriter w;
  const cv::Mat chelsea = test::photo_sized("chelsea.png", {45, 30});
  const cv::Mat astronaut = test::photo_sized("astronaut.png", {40, 40});
  const cv::Mat coffee = test::photo_sized("coffee.png", {31, 44});
  const cv::Mat camera = test::photo_sized("camera.png", {28, 36});

  w.record(w.good("chelsea", chelsea, spec, 0.25));      // 1 ok
  json r2 = w.good("astronaut", astronaut, spec, -1.0);  // 2 ok, transform in a file
  iotest::write_file(w.dir() + "/t/astronaut.json", r2["transform"].dump());
  r2["transform"] = "t/astronaut.json";
  w.record(r2);
  w.line("{\"observation\": \"obs/chelsea.png\", ");  // 3 not JSON
  json r4 = w.good("chelsea", chelsea, spec, 0.5);    // 4 the executed pick is 3 px off
  r4["executed_action"]["pick"][0] = r4["executed_action"]["pick"][0].get<double>() + 3.0;
  w.record(r4);
  json r5 = w.good("coffee", coffee, spec, 1.0);  // 5 another element's (consistent) transform
  const int recorded = r5["transform"]["element"].get<int>();
  const int other = (recorded + 1) % 8;
  TransformRecord wrong = make_record(spec, coffee.size(), other);
  wrong.scorer = "moments";
  r5["transform"] = to_json(wrong);
  r5["executed_action"] = executed_for(r5["canonical_action"], r5["transform"]);
  w.record(r5);
  json r6 = w.good("camera", camera, spec, 0.0);  // 6 the observation is missing
  r6["observation"] = "obs/missing.png";
  w.record(r6);
  json r7 = w.good("camera", camera, spec, 0.0);  // 7 a malformed transform record
  r7["transform"]["from_canonical"][0][2] = 1000.0;
  w.record(r7);
  json r8 = w.good("coffee", coffee, spec, 2.0);  // 8 ok, with an instruction
  r8["instruction"] = "pick the cup";
  w.record(r8);
  json r9 = w.good("camera", camera, spec, 0.3);  // 9 the executed angle is 0.5 rad off
  r9["executed_action"]["angle"] = r9["executed_action"]["angle"].get<double>() + 0.5;
  w.record(r9);
  w.line("   ");                                   // 10 blank: no record
  json r11 = w.good("camera", camera, spec, 0.1);  // 11 the executed action has no /pick
  r11["executed_action"].erase("pick");
  w.record(r11);
  json r12 = w.good("astronaut", astronaut, spec, 0.7);  // 12 ok, the record under "eq"
  r12["eq"] = r12["transform"];
  r12.erase("transform");
  w.record(r12);
  json r13 = w.good("chelsea", chelsea, spec, 0.9);  // 13 ok: 2 pi off is the same angle
  r13["executed_action"]["angle"] =
      r13["executed_action"]["angle"].get<double>() + 2 * std::numbers::pi;
  w.record(r13);
  w.save();

  MomentsScorer scorer;
  const RunsAudit audit = run_runs_audit(w.log_path(), options_for(spec), pick_schema(), scorer);
  EXPECT_EQ(audit.records, 12);
  EXPECT_EQ(audit.ok, 5);
  EXPECT_EQ(audit.wrong(), 3);
  EXPECT_EQ(audit.unreadable(), 4);
  EXPECT_EQ(audit.status(), kExitTrouble);
  std::vector<long> lines;
  for (const auto& r : audit.flagged)
    lines.push_back(r.line);
  EXPECT_EQ(lines, (std::vector<long>{3, 4, 5, 6, 7, 9, 11}));

  using S = RunRecord::Status;
  EXPECT_EQ(flagged_at(audit, 3)->status, S::unreadable);
  EXPECT_NE(flagged_at(audit, 3)->problems[0].message.find("not valid JSON"), std::string::npos);
  EXPECT_EQ(flagged_at(audit, 4)->status, S::wrong);
  EXPECT_EQ(problems_of(*flagged_at(audit, 4)), std::vector<std::string>{"action /pick"});
  EXPECT_NEAR(flagged_at(audit, 4)->problems[0].distance, 3.0, 1e-9);
  EXPECT_EQ(flagged_at(audit, 5)->status, S::wrong);
  EXPECT_EQ(problems_of(*flagged_at(audit, 5)),
            (std::vector<std::string>{"transform element", "transform to_canonical",
                                      "transform from_canonical"}));
  EXPECT_EQ(flagged_at(audit, 5)->problems[0].found, other);
  EXPECT_EQ(flagged_at(audit, 5)->problems[0].expected, recorded);
  // Matrices are written without negative zeros (a quarter turn's cosine is -0.0 or 0.0).
  for (const RunProblem& p : flagged_at(audit, 5)->problems) {
    const std::string text = p.found.dump() + p.expected.dump();
    EXPECT_EQ(text.find("-0.0"), std::string::npos) << text;
  }
  EXPECT_EQ(flagged_at(audit, 6)->status, S::unreadable);
  EXPECT_NE(flagged_at(audit, 6)->problems[0].message.find("missing.png"), std::string::npos);
  EXPECT_EQ(flagged_at(audit, 7)->status, S::unreadable);
  EXPECT_NE(flagged_at(audit, 7)->problems[0].message.find("from_canonical"), std::string::npos);
  EXPECT_EQ(flagged_at(audit, 9)->status, S::wrong);
  EXPECT_EQ(problems_of(*flagged_at(audit, 9)), std::vector<std::string>{"action /angle"});
  EXPECT_NEAR(flagged_at(audit, 9)->problems[0].distance, 0.5, 1e-9);
  EXPECT_EQ(flagged_at(audit, 11)->status, S::unreadable);
  EXPECT_NE(flagged_at(audit, 11)->problems[0].message.find("/pick"), std::string::npos);

  // Field statistics cover the checked records: 5 ok + 3 wrong.
  ASSERT_EQ(audit.fields.size(), 3u);
  EXPECT_EQ(audit.fields[0].path(), "/pick");
  EXPECT_EQ(audit.fields[0].count(), 8);
  EXPECT_EQ(audit.fields[0].beyond(), 1);

  const json report = to_json(audit);
  EXPECT_EQ(report["status"], 2);
  EXPECT_EQ(report["flagged"].size(), 7u);
  EXPECT_EQ(report["flagged"][1]["problems"][0]["what"], "/pick");
}

TEST(CheckRunsAudit, ACleanLogPassesAndAWrongOneFails) {
  const OrbitSpec spec = test::make_spec("C4");
  MomentsScorer scorer;
  LogWriter clean;
  for (const char* name : {"chelsea.png", "coins.png", "astronaut.png"}) {
    for (const cv::Size size : {cv::Size(3, 5), cv::Size(225, 224), cv::Size(320, 160)})
      clean.record(clean.good(std::string(name) + std::to_string(size.width),
                              test::photo_sized(name, size), spec, 0.4));
  }
  clean.save();
  const RunsAudit ok = run_runs_audit(clean.log_path(), options_for(spec), pick_schema(), scorer);
  EXPECT_EQ(ok.records, 9);
  EXPECT_EQ(ok.ok, 9);
  EXPECT_EQ(ok.status(), kExitSuccess);

  // The same log audited with another group: every transform is now wrong, no record unreadable.
  const RunsAudit other =
      run_runs_audit(clean.log_path(), options_for(test::make_spec("D4")), pick_schema(), scorer);
  EXPECT_EQ(other.unreadable(), 0);
  EXPECT_EQ(other.wrong(), 9);
  EXPECT_EQ(other.status(), kExitViolation);
  EXPECT_EQ(other.flagged[0].problems[0].what, "group");
}

// A value as a sender that holds it in float32 (eq-serve in front of openpi) sends it.
json as_float32(const json& value) {
  if (value.is_number_float())
    return static_cast<double>(static_cast<float>(value.get<double>()));
  if (!value.is_structured())
    return value;
  json out = value;
  for (auto& element : out)
    element = as_float32(element);
  return out;
}

TEST(CheckRunsAudit, ValuesSentInSinglePrecisionAreComparedInIt) {
  const OrbitSpec spec = test::make_spec("C4");
  MomentsScorer scorer;
  LogWriter unmarked;
  LogWriter marked;
  std::vector<json> records;
  for (const cv::Size size : {cv::Size(225, 224), cv::Size(320, 160)}) {
    for (const double t : {0.1, 0.7, 1.3, 2.9}) {
      const std::string name = "s" + std::to_string(size.width) + "_" + std::to_string(t);
      json r = unmarked.good(name, test::photo_sized("astronaut.png", size), spec, t);
      marked.good(name, test::photo_sized("astronaut.png", size), spec, t);
      // Coordinates of 100 to 320 px, where float32's step is 7.6e-6 to 3.1e-5 px.
      r["canonical_action"]["pick"] = {150.3 + t, 97.1 + size.height / 2.0};
      r["executed_action"] = as_float32(executed_for(r["canonical_action"], r["transform"]));
      records.push_back(r);
    }
  }
  for (const json& r : records)
    unmarked.record(r);
  unmarked.save();
  // Rounding to float32 moves such coordinates by up to 1.5e-5 px: more than the exact
  // orbit's 1e-6 px, so the log read as double precision fails.
  const RunsAudit strict =
      run_runs_audit(unmarked.log_path(), options_for(spec), pick_schema(), scorer);
  EXPECT_GT(strict.wrong(), 0);
  EXPECT_EQ(strict.unreadable(), 0);

  for (json r : records) {
    r["executed_float32"] = {"/pick", "/angle"};
    marked.record(r);
  }
  json off = records[2];  // 9: a real error of 1e-3 px is still one
  off["executed_float32"] = {"/pick"};
  off["executed_action"]["pick"][1] = static_cast<double>(
      static_cast<float>(off["executed_action"]["pick"][1].get<double>() + 1e-3));
  marked.record(off);
  json missing = records[0];  // 10: a pointer executed_action has not
  missing["executed_float32"] = {"/place"};
  marked.record(missing);
  json not_a_list = records[1];  // 11
  not_a_list["executed_float32"] = "/pick";
  marked.record(not_a_list);
  marked.save();
  const RunsAudit audit =
      run_runs_audit(marked.log_path(), options_for(spec), pick_schema(), scorer);
  EXPECT_EQ(audit.records, 11);
  EXPECT_EQ(audit.ok, 8);
  ASSERT_NE(flagged_at(audit, 9), nullptr);
  EXPECT_EQ(problems_of(*flagged_at(audit, 9)), std::vector<std::string>{"action /pick"});
  ASSERT_NE(flagged_at(audit, 10), nullptr);
  EXPECT_EQ(flagged_at(audit, 10)->problems[0].check, "unreadable");
  EXPECT_NE(flagged_at(audit, 10)->problems[0].message.find("\"/place\""), std::string::npos)
      << flagged_at(audit, 10)->problems[0].message;
  ASSERT_NE(flagged_at(audit, 11), nullptr);
  EXPECT_EQ(flagged_at(audit, 11)->problems[0].check, "unreadable");
  EXPECT_EQ(audit.status(), kExitTrouble);
}

TEST(CheckRunsAudit, TheRootReplacesTheLogsFolder) {
  const OrbitSpec spec = test::make_spec("C4");
  LogWriter w;
  w.record(w.good("a", test::photo_sized("coffee.png", {20, 12}), spec, 0.0));
  w.save();
  const std::string elsewhere = iotest::temp_dir();
  iotest::write_file(elsewhere + "/runs.jsonl", iotest::read_file(w.log_path()));
  MomentsScorer scorer;
  RunsAuditOptions o = options_for(spec);
  EXPECT_EQ(run_runs_audit(elsewhere + "/runs.jsonl", o, pick_schema(), scorer).unreadable(), 1);
  o.root = w.dir();
  EXPECT_EQ(run_runs_audit(elsewhere + "/runs.jsonl", o, pick_schema(), scorer).status(),
            kExitSuccess);
}

TEST(CheckRunsAudit, AMissingLogIsTrouble) {
  MomentsScorer scorer;
  EXPECT_THROW(run_runs_audit("/nonexistent/runs.jsonl", options_for(test::make_spec("C4")),
                              pick_schema(), scorer),
               Error);
}

}  // namespace
}  // namespace eq::check
