#include "eq/dataset/rlds.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "eq/batch/ordered_pool.hpp"
#include "eq/dataset/file_run.hpp"
#include "eq/dataset/rlds_images.hpp"
#include "eq/dataset/step_canonicalizer.hpp"
#include "eq/dataset/tfrecord.hpp"
#include "eq/error.hpp"
#include "eq/io/atomic_file.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "tensorflow/core/example/example.pb.h"

namespace eq::dataset {
namespace {

constexpr const char* kRldsStepPrefix = "steps/";

// A float feature of the steps: its key, its pointer in the step document, values per step.
struct RldsFloatFeature {
  std::string key;
  std::vector<std::string> path;  // "steps/observation/state" -> {"observation", "state"}
  std::size_t per_step = 0;
  tensorflow::FloatList* list = nullptr;
};

struct RldsStepTask {
  int step = 0;
  std::vector<std::string> encoded;  // one per --image key
  action::Json document;             // null without a schema
};

struct RldsStepResult {
  std::vector<std::string> encoded;
  action::Json document;
  std::string record_line;
};

std::vector<std::string> rlds_split_path(const std::string& rest) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t slash = rest.find('/', begin);
    parts.push_back(rest.substr(begin, slash - begin));
    if (slash == std::string::npos)
      return parts;
    begin = slash + 1;
  }
}

action::Json& rlds_member(action::Json& document, const std::vector<std::string>& path) {
  action::Json* node = &document;
  for (const auto& part : path)
    node = &(*node)[part];
  return *node;
}

const action::Json* rlds_find_member(const action::Json& document,
                                     const std::vector<std::string>& path) {
  const action::Json* node = &document;
  for (const auto& part : path) {
    if (!node->is_object() || !node->contains(part))
      return nullptr;
    node = &(*node)[part];
  }
  return node;
}

class RldsShard {
 public:
  RldsShard(const DatasetOptions& options, const StepCanonicalizer& canonicalizer, int threads)
      : m_options(options), m_canonicalizer(canonicalizer), m_threads(threads) {}

  void run(const std::string& input, const std::string& output, const std::string& records,
           batch::Progress& progress) {
    TfRecordReader reader(input);
    const bool replace = m_options.overwrite || m_options.resume;
    TfRecordWriter writer(output, replace, m_options.fsync);
    io::AtomicFile record_file(records, replace, m_options.fsync);
    while (auto data = reader.next()) {
      tensorflow::Example example;
      if (!example.ParseFromString(*data))
        throw Error(reader.where() + " is not a tf.train.Example");
      episode(example, reader.where(), reader.index(), record_file, progress);
      writer.write(serialize(example, reader.where()));
    }
    commit_outputs(
        m_options, output, [&] { writer.commit(); }, record_file);
  }

 private:
  void episode(tensorflow::Example& example, const std::string& where, long index,
               io::AtomicFile& record_file, batch::Progress& progress) const {
    auto& features = *example.mutable_features()->mutable_feature();
    // The images of the --image keys, one bytes list each.
    std::vector<tensorflow::BytesList*> images;
    for (const auto& key : m_options.images)
      images.push_back(&rlds_image_list(example, key, where));
    const int steps = images[0]->value_size();
    for (std::size_t i = 1; i < images.size(); ++i) {
      if (images[i]->value_size() != steps) {
        throw Error(where + " feature " + quote(m_options.images[i]) + " has " +
                    std::to_string(images[i]->value_size()) + " images, not one per step (" +
                    std::to_string(steps) + " in " + quote(m_options.images[0]) + ")");
      }
    }
    // The float features of the steps, for the step documents.
    std::vector<RldsFloatFeature> floats;
    if (m_canonicalizer.has_schema()) {
      std::map<std::string, tensorflow::Feature*> sorted;  // key order: one layout
      for (auto& [key, feature] : features) {
        if (key.rfind(kRldsStepPrefix, 0) == 0 && feature.has_float_list())
          sorted.emplace(key, &feature);
      }
      for (const auto& [key, feature] : sorted) {
        const int count = feature->float_list().value_size();
        if (steps == 0 ? count != 0 : count % steps != 0) {
          throw Error(where + " feature " + quote(key) + " has " + std::to_string(count) +
                      " values, not a multiple of the " + std::to_string(steps) + " steps");
        }
        if (steps == 0)
          continue;
        const std::string rest = key.substr(std::string_view(kRldsStepPrefix).size());
        floats.push_back({key, rlds_split_path(rest), static_cast<std::size_t>(count / steps),
                          feature->mutable_float_list()});
      }
    }

    int next_step = 0;
    const std::function<std::optional<RldsStepTask>()> next = [&]() -> std::optional<RldsStepTask> {
      if (next_step >= steps)
        return std::nullopt;
      RldsStepTask task;
      task.step = next_step++;
      // Moved, not copied: emit() puts the canonical image in its place.
      for (auto* list : images)
        task.encoded.push_back(std::move(*list->mutable_value(task.step)));
      if (!floats.empty()) {
        task.document = action::Json::object();
        for (const auto& f : floats) {
          const auto& values = f.list->value();
          action::Json& member = rlds_member(task.document, f.path);
          member = action::Json::array();
          for (std::size_t k = 0; k < f.per_step; ++k)
            member.push_back(static_cast<double>(values.Get(
                static_cast<int>(static_cast<std::size_t>(task.step) * f.per_step + k))));
        }
      }
      return task;
    };
    const std::function<RldsStepResult(RldsStepTask&, int)> work = [&](RldsStepTask& task,
                                                                       int worker) {
      const std::string at = where + " step " + std::to_string(task.step);
      std::vector<cv::Mat> decoded;
      for (std::size_t i = 0; i < task.encoded.size(); ++i) {
        const std::string& bytes = task.encoded[i];
        const std::string what = at + " " + quote(m_options.images[i]);
        if (bytes.empty())
          throw Error(what + " is an empty image");
        const io::ByteSpan span(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
        decoded.push_back(io::decode_image(span, {}, what).image);
      }
      const TransformRecord record =
          m_canonicalizer.canonicalize(decoded, m_options.images, worker, at);
      RldsStepResult result;
      io::WriteOptions png;
      png.format = io::Format::png;
      png.png_level = m_options.png_level;
      for (const auto& image : decoded)
        result.encoded.push_back(io::encode(image, png));
      if (!floats.empty())
        result.document = m_canonicalizer.map_step(task.document, record, at);
      nlohmann::json line = to_json(record);
      line["episode"] = index;
      line["step"] = task.step;
      result.record_line = line.dump() + "\n";
      return result;
    };
    int emitted = 0;
    const std::function<void(RldsStepResult&)> emit = [&](RldsStepResult& result) {
      const int step = emitted++;
      for (std::size_t i = 0; i < images.size(); ++i)
        *images[i]->mutable_value(step) = std::move(result.encoded[i]);
      for (const auto& f : floats) {
        const std::string at = where + " step " + std::to_string(step) + " " + quote(f.key);
        const action::Json* values = rlds_find_member(result.document, f.path);
        if (!values || !values->is_array() || values->size() != f.per_step)
          throw Error(at + ": the schema changed the shape of the feature");
        auto* list = f.list->mutable_value();
        for (std::size_t k = 0; k < f.per_step; ++k) {
          if (!(*values)[k].is_number())
            throw Error(at + ": the schema made value " + std::to_string(k) + " no number");
          list->Set(static_cast<int>(static_cast<std::size_t>(step) * f.per_step + k),
                    static_cast<float>((*values)[k].get<double>()));
        }
      }
      record_file.write(result.record_line);
      progress.advance();
    };
    batch::run_in_order<RldsStepTask, RldsStepResult>(
        m_threads, 2 * static_cast<std::size_t>(m_threads), next, work, emit);
  }

  // The Example with its map entries in key order, so that a shard's bytes depend only on its
  // content (a run with -j 4, on another host, or resumed, writes the same bytes).
  // The string is sized once (ByteSizeLong, which also caches the sizes the serialization
  // uses): a growing string zero-filled and copied each episode of many megabytes again.
  static std::string serialize(const tensorflow::Example& example, const std::string& where) {
    const std::size_t size = example.ByteSizeLong();
    if (size > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw Error(where + ": the canonical episode is over 2 GiB, more than protobuf writes");
    std::string bytes(size, '\0');
    {
      google::protobuf::io::ArrayOutputStream stream(bytes.data(), static_cast<int>(size));
      google::protobuf::io::CodedOutputStream coded(&stream);
      coded.SetSerializationDeterministic(true);
      example.SerializeWithCachedSizes(&coded);
      if (coded.HadError() || static_cast<std::size_t>(coded.ByteCount()) != size)
        throw Error(where + ": the canonical episode cannot be serialized");
    }
    return bytes;
  }

  const DatasetOptions& m_options;
  const StepCanonicalizer& m_canonicalizer;
  int m_threads;
};

// A feature's values as text for messages: one bytes value is its size, numbers as they are.
std::string rlds_feature_value(const tensorflow::Feature& f, int i) {
  if (f.has_bytes_list())
    return std::to_string(f.bytes_list().value(i).size()) + " bytes";
  if (f.has_float_list())
    return std::to_string(f.float_list().value(i));
  return std::to_string(f.int64_list().value(i));
}

int rlds_feature_size(const tensorflow::Feature& f) {
  return f.has_bytes_list()   ? f.bytes_list().value_size()
         : f.has_float_list() ? f.float_list().value_size()
                              : f.int64_list().value_size();
}

bool rlds_same_value(const tensorflow::Feature& a, const tensorflow::Feature& b, int i) {
  if (a.has_bytes_list())
    return a.bytes_list().value(i) == b.bytes_list().value(i);
  if (a.has_float_list()) {
    const float x = a.float_list().value(i), y = b.float_list().value(i);
    return std::memcmp(&x, &y, sizeof x) == 0;  // bit for bit: -0.0 and NaN included
  }
  return a.int64_list().value(i) == b.int64_list().value(i);
}

// The first difference between two episodes (tf.train.Example) of one record, or nothing.
std::optional<std::string> rlds_compare_examples(const std::string& fresh,
                                                 const std::string& existing,
                                                 const std::string& where) {
  tensorflow::Example a, b;
  if (!b.ParseFromString(existing))
    return where + " is not a tf.train.Example";
  if (!a.ParseFromString(fresh))
    throw Error(where + ": the fresh episode does not parse");
  const auto& fa = a.features().feature();
  const auto& fb = b.features().feature();
  for (const auto& [key, value] :
       std::map<std::string, tensorflow::Feature>(fa.begin(), fa.end())) {
    const auto other = fb.find(key);
    const std::string at = where + " feature " + quote(key);
    if (other == fb.end())
      return at + " is missing";
    const tensorflow::Feature& existing_value = other->second;
    if (value.kind_case() != existing_value.kind_case())
      return at + " holds another kind of list";
    const int n = rlds_feature_size(value);
    if (rlds_feature_size(existing_value) != n) {
      return at + " holds " + std::to_string(rlds_feature_size(existing_value)) +
             " values, canonicalizing again gives " + std::to_string(n);
    }
    for (int i = 0; i < n; ++i) {
      if (!rlds_same_value(value, existing_value, i)) {
        return at + " value " + std::to_string(i) + ": recorded " +
               rlds_feature_value(existing_value, i) + ", canonicalizing again gives " +
               rlds_feature_value(value, i) + (value.has_bytes_list() ? " (other bytes)" : "");
      }
    }
  }
  for (const auto& [key, value] : fb) {
    if (fa.find(key) == fa.end())
      return where + " feature " + quote(key) + " is not one canonicalizing again writes";
  }
  return where + " holds the same features, serialized otherwise";
}

// The first difference between two shards, record by record, or nothing.
std::optional<std::string> rlds_compare_shards(const std::string& fresh,
                                               const std::string& existing) {
  TfRecordReader a(fresh);
  TfRecordReader b(existing);
  for (long record = 0;; ++record) {
    const std::optional<std::string> ra = a.next();
    const std::optional<std::string> rb = b.next();
    const std::string where = "record " + std::to_string(record);
    if (!ra && !rb)
      return std::nullopt;
    if (!rb)
      return where + " is missing (the shard ends early)";
    if (!ra)
      return where + " is one record too many";
    if (*ra != *rb)
      return rlds_compare_examples(*ra, *rb, where);
  }
}

}  // namespace

int run_rlds(const DatasetOptions& options) {
  const FormatRun format{"rlds",
                         "the images of the listed features, canonical and PNG-encoded; the float "
                         "features the action schema names, in the canonical frame; nothing else",
                         {"dataset_info.json", "features.json"},
                         rlds_compare_shards,
                         {{"png_level", options.png_level}}};
  return run_format(options, format, [&](const StepCanonicalizer& canonicalizer, int threads) {
    auto shard = std::make_shared<RldsShard>(options, canonicalizer, threads);
    return FileWork(
        [shard](const std::string& input, const std::string& output, const std::string& records,
                batch::Progress& progress) { shard->run(input, output, records, progress); });
  });
}

}  // namespace eq::dataset
