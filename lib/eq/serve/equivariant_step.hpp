#pragma once
// The equivariant wrapping of one policy step, independent of any protocol: canonicalize the
// camera image, turn further images the same way, and map the server's canonical-frame action
// back to the observation's frame.
//
// Canonicalizer owns the scorer, which is not thread-safe (a network keeps buffers): canonicalize()
// holds a lock for the scoring, so steps of concurrent requests are canonicalized one at a time;
// everything else of a step runs in parallel. The record is eq-canon's (record.hpp): the audit
// (eq-check runs) re-canonicalizes the logged observation with the same options and must find the
// same record.
//
// ActionMapper is eq-uncanon's schema (action/uncanon.hpp read_schema: a preset, a schema file, -f
// shorthands, bounds) applied through the record's from_canonical (action/calibration.hpp
// frame_map_for); it is immutable after construction and safe to share between threads.

#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <set>
#include <string>
#include <vector>

#include "eq/action/json.hpp"
#include "eq/action/schema.hpp"
#include "eq/orbit.hpp"
#include "eq/record.hpp"
#include "eq/score/scorer.hpp"
#include "eq/serve/ndarray.hpp"

namespace eq::serve {

struct CanonicalView {
  TransformRecord record;
  cv::Mat image;  // element record.element of the orbit: the canonical image
};

class Canonicalizer {
 public:
  Canonicalizer(const OrbitSpec& spec, std::unique_ptr<Scorer> scorer, double tie_tolerance);

  // Throws eq::Error for an image the library cannot act on or a scorer failure.
  CanonicalView canonicalize(const cv::Mat& image);
  // `image` (another camera) turned by the element of `record`, on its own canvas, with the
  // record's shift: exactly as the first image was turned when it has the first image's size.
  cv::Mat turn_like(const cv::Mat& image, const TransformRecord& record) const;
  const OrbitSpec& spec() const { return m_spec; }
  std::string scorer_name() const { return m_scorer->name(); }

 private:
  TransformRecord canonicalize_orbit(const Orbit& orbit, const std::vector<double>& scores) const;

  OrbitSpec m_spec;
  std::unique_ptr<Scorer> m_scorer;
  double m_tie_tolerance;
  std::mutex m_mutex;
};

class ActionMapper {
 public:
  explicit ActionMapper(action::Schema schema) : m_schema(std::move(schema)) {}

  // The schema's world map is an approximation (its calibration says why: a perspective camera):
  // eq-serve warns once and marks every logged step, as eq-uncanon marks its actions.
  bool approximate() const;
  std::string approximation() const;

  // The canonical-frame action mapped into the frame of the record's input. Throws eq::Error
  // naming the field when the action does not fit the schema.
  action::Json to_observation(const action::Json& canonical, const TransformRecord& record) const;
  const action::Schema& schema() const { return m_schema; }

 private:
  action::Schema m_schema;
};

// Says once on stderr, per image member, how its array was read (H x W x C or C x H x W, and
// whether detected or given with --layout); thread-safe.
class LayoutNotes {
 public:
  void note(const std::string& pointer, const std::vector<std::int64_t>& shape, ImageLayout read,
            ImageLayout asked);

 private:
  std::mutex m_mutex;
  std::set<std::string> m_said;
};

}  // namespace eq::serve
