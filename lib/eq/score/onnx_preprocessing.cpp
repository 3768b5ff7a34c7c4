#include "eq/score/onnx_preprocessing.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/imgproc.hpp"
#include "eq/json_limits.hpp"

namespace eq {
namespace {

using json = nlohmann::json;

const std::vector<std::string> kKeys = {"kind",   "group",  "input_size", "resize", "channels",
                                        "scale",  "mean",   "std",        "layout", "reference",
                                        "output", "fields", "pool"};

// Reads and checks one file's keys, naming the file in every message.
class Reader {
 public:
  Reader(const json& doc, const std::string& path) : m_doc(doc), m_source(quote(path)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw Error("the pre-processing file " + m_source + ": \"" + key + "\" " + what);
  }
  bool has(const std::string& key) const { return m_doc.contains(key); }
  const json& at(const std::string& key) const { return m_doc.at(key); }

  std::string text(const std::string& key, const std::vector<std::string>& allowed) const {
    const json& value = at(key);
    std::string list;
    for (const auto& name : allowed) {
      list += (list.empty() ? "" : ", ") + name;
    }
    if (!value.is_string()) {
      fail(key, "must be one of " + list + ", not " + value.dump());
    }
    const std::string name = value.get<std::string>();
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      fail(key, "must be one of " + list + ", not " + quote(name) + did_you_mean(name, allowed));
    }
    return name;
  }

  double number(const json& value, const std::string& key) const {
    if (!value.is_number() || !std::isfinite(value.get<double>())) {
      fail(key, "must hold finite numbers, not " + value.dump());
    }
    return value.get<double>();
  }

  int count(const std::string& key, int lowest, int highest) const {
    const json& value = at(key);
    if (!value.is_number_integer() || value.get<long long>() < lowest ||
        value.get<long long>() > highest) {
      fail(key, "must be an integer from " + std::to_string(lowest) + " to " +
                    std::to_string(highest) + ", not " + value.dump());
    }
    return value.get<int>();
  }

  // One number, or one per channel.
  std::vector<double> per_channel(const std::string& key, int channels, double fallback) const {
    if (!has(key)) {
      return std::vector<double>(static_cast<std::size_t>(channels), fallback);
    }
    const json& value = at(key);
    if (value.is_number()) {
      return std::vector<double>(static_cast<std::size_t>(channels), number(value, key));
    }
    if (!value.is_array() || (value.size() != 1 && value.size() != std::size_t(channels))) {
      fail(key, "must be a number or an array of 1" +
                    (channels > 1 ? " or " + std::to_string(channels) : std::string()) +
                    " numbers (one per input channel), not " + value.dump());
    }
    std::vector<double> values;
    for (const auto& v : value) {
      values.push_back(number(v, key));
    }
    values.resize(static_cast<std::size_t>(channels), values.front());
    return values;
  }

 private:
  const json& m_doc;
  std::string m_source;
};

std::vector<double> read_reference_file(const std::string& path, const Reader& reader) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    reader.fail("reference", "names the file " + quote(path) + ", which cannot be opened");
  }
  const std::string text = read_json_text(in, quote(path));
  std::vector<double> values;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '[') {
    check_json_limits(text, quote(path));
    const json doc = json::parse(text, nullptr, false);
    if (doc.is_discarded() || !doc.is_array()) {
      reader.fail("reference", "names " + quote(path) + ", which is not a JSON array");
    }
    for (const auto& v : doc) {
      values.push_back(reader.number(v, "reference"));
    }
    return values;
  }
  std::string cleaned = text;
  std::replace(cleaned.begin(), cleaned.end(), ',', ' ');
  std::istringstream numbers(cleaned);
  std::string word;
  while (numbers >> word) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(word, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != word.size() || !std::isfinite(v)) {
      reader.fail("reference", "names " + quote(path) + ", which holds " + quote(word) +
                                   ", not a finite number");
    }
    values.push_back(v);
  }
  return values;
}

}  // namespace

std::string to_string(OnnxKind kind) {
  switch (kind) {
    case OnnxKind::reference:
      return "reference";
    case OnnxKind::scalar:
      return "scalar";
    case OnnxKind::group:
      return "group";
  }
  return "?";
}

OnnxPreprocessing parse_onnx_preprocessing(const json& doc, const std::string& path) {
  if (!doc.is_object()) {
    throw Error("the pre-processing file " + quote(path) + " must hold a JSON object, not " +
                doc.dump().substr(0, 40));
  }
  const Reader reader(doc, path);
  for (const auto& [key, value] : doc.items()) {
    if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end()) {
      throw Error("the pre-processing file " + quote(path) + " has an unknown key " + quote(key) +
                  did_you_mean(key, kKeys));
    }
  }
  OnnxPreprocessing pre;
  pre.path = path;
  if (!reader.has("kind")) {
    reader.fail("kind", "is missing (reference, scalar or group)");
  }
  const std::string kind = reader.text("kind", {"reference", "scalar", "group"});
  pre.kind = kind == "reference" ? OnnxKind::reference
             : kind == "group"   ? OnnxKind::group
                                 : OnnxKind::scalar;
  if (reader.has("group")) {
    const json& value = reader.at("group");
    if (!value.is_string()) {
      reader.fail("group", "must be a group name such as \"C4\", not " + value.dump());
    }
    try {
      pre.group = Group::parse(value.get<std::string>());
    } catch (const Error& e) {
      reader.fail("group", std::string("is wrong: ") + e.what());
    }
  } else if (pre.kind == OnnxKind::group) {
    reader.fail("group", "is missing: a network of the \"group\" kind is made for one group");
  }
  if (reader.has("input_size")) {
    const json& value = reader.at("input_size");
    if (!value.is_array() || value.size() != 2 || !value[0].is_number_integer() ||
        !value[1].is_number_integer() || value[0].get<long long>() < 1 ||
        value[1].get<long long>() < 1 || value[0].get<long long>() > 16384 ||
        value[1].get<long long>() > 16384) {
      reader.fail("input_size",
                  "must be [width, height], two integers from 1 to 16384, not " + value.dump());
    }
    pre.input_size = cv::Size(value[0].get<int>(), value[1].get<int>());
  }
  if (reader.has("resize")) {
    const std::string mode = reader.text("resize", {"area", "linear", "nearest"});
    pre.resize = mode == "area"     ? cv::INTER_AREA
                 : mode == "linear" ? cv::INTER_LINEAR
                                    : cv::INTER_NEAREST;
  }
  if (!reader.has("channels")) {
    reader.fail("channels", "is missing (grey, rgb or bgr)");
  }
  const std::string channels = reader.text("channels", {"grey", "gray", "rgb", "bgr"});
  pre.channels = channels == "rgb"   ? OnnxChannels::rgb
                 : channels == "bgr" ? OnnxChannels::bgr
                                     : OnnxChannels::grey;
  if (reader.has("scale")) {
    pre.scale = reader.number(reader.at("scale"), "scale");
  }
  pre.mean = reader.per_channel("mean", pre.input_channels(), 0.0);
  pre.std = reader.per_channel("std", pre.input_channels(), 1.0);
  for (const double s : pre.std) {
    if (!(s > 0)) {
      reader.fail("std", "must hold numbers > 0, not " + reader.at("std").dump());
    }
  }
  if (reader.has("layout")) {
    reader.text("layout", {"nchw"});
  }
  if (reader.has("reference") != (pre.kind == OnnxKind::reference)) {
    reader.fail("reference", pre.kind == OnnxKind::reference
                                 ? "is missing: a network of the \"reference\" kind needs it"
                                 : "belongs to the \"reference\" kind only, not \"" + kind + "\"");
  }
  if (reader.has("reference")) {
    const json& value = reader.at("reference");
    if (value.is_string()) {
      const auto file = std::filesystem::path(path).parent_path() / value.get<std::string>();
      pre.reference = read_reference_file(file.string(), reader);
    } else if (value.is_array()) {
      for (const auto& v : value) {
        pre.reference.push_back(reader.number(v, "reference"));
      }
    } else {
      reader.fail("reference",
                  "must be an array of numbers or a file name, not " + value.dump().substr(0, 40));
    }
    if (std::all_of(pre.reference.begin(), pre.reference.end(), [](double v) { return v == 0; })) {
      reader.fail("reference", "must have at least one number that is not 0 (it has " +
                                   std::to_string(pre.reference.size()) + " numbers, all 0)");
    }
  }
  if (reader.has("output")) {
    const json& value = reader.at("output");
    if (value.is_number_integer() && value.get<long long>() >= 0) {
      pre.output = std::to_string(value.get<long long>());  // an index of a tuple or list
    } else if (!value.is_string() || value.get<std::string>().empty()) {
      reader.fail("output",
                  "must be the name of an output of the network (or, for a TorchScript model "
                  "that returns a tuple or list, an index from 0), not " +
                      value.dump());
    } else {
      pre.output = value.get<std::string>();
    }
  }
  for (const char* key : {"fields", "pool"}) {
    if (reader.has(key) && pre.kind != OnnxKind::group) {
      reader.fail(key, "belongs to the \"group\" kind only, not \"" + kind + "\"");
    }
  }
  if (reader.has("fields")) {
    pre.fields = reader.count("fields", 1, 1 << 20);
  }
  if (reader.has("pool")) {
    pre.pool_max = reader.text("pool", {"mean", "max"}) == "max";
  }
  return pre;
}

OnnxPreprocessing read_onnx_preprocessing(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error("cannot open the pre-processing file " + quote(path));
  }
  const std::string text = read_json_text(in, quote(path));
  check_json_limits(text, quote(path));
  const json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded()) {
    throw Error("the pre-processing file " + quote(path) + " is not valid JSON");
  }
  return parse_onnx_preprocessing(doc, path);
}

cv::Size onnx_input_size(const OnnxPreprocessing& pre, cv::Size canvas) {
  return pre.input_size.value_or(canvas);
}

void onnx_preprocess(const cv::Mat& image, const OnnxPreprocessing& pre, float* out) {
  const int depth = image.depth();
  const double scale = pre.scale.value_or(depth == CV_8U    ? 1.0 / 255
                                          : depth == CV_16U ? 1.0 / 65535
                                                            : 1.0);
  cv::Mat samples;
  image.convertTo(samples, CV_32F, scale);
  // Alpha is dropped; grey is made from colour by cv::cvtColor's weights (R, G, B order).
  if (samples.channels() == 2) {
    cv::extractChannel(samples, samples, 0);
  } else if (samples.channels() == 4) {
    eq::cvt_color(samples, samples, cv::COLOR_RGBA2RGB);
  }
  if (pre.channels == OnnxChannels::grey && samples.channels() == 3) {
    eq::cvt_color(samples, samples, cv::COLOR_RGB2GRAY);
  } else if (pre.channels != OnnxChannels::grey && samples.channels() == 1) {
    eq::cvt_color(samples, samples, cv::COLOR_GRAY2RGB);
  }
  if (pre.channels == OnnxChannels::bgr) {
    eq::cvt_color(samples, samples, cv::COLOR_RGB2BGR);
  }
  const cv::Size size = onnx_input_size(pre, samples.size());
  if (size != samples.size()) {
    eq::resize(samples, samples, size, pre.resize);
  }
  const int channels = pre.input_channels();
  std::vector<cv::Mat> planes(static_cast<std::size_t>(channels));
  const std::size_t plane = static_cast<std::size_t>(size.area());
  for (int c = 0; c < channels; ++c) {
    // Each plane is a view of the output, so split() writes the floats in place.
    planes[static_cast<std::size_t>(c)] =
        cv::Mat(size, CV_32F, out + static_cast<std::size_t>(c) * plane);
  }
  cv::split(samples, planes);
  for (int c = 0; c < channels; ++c) {
    const auto i = static_cast<std::size_t>(c);
    // parse_onnx_preprocessing gives one value per channel; one value serves all.
    const double mean = pre.mean.at(pre.mean.size() == 1 ? 0 : i);
    const double sd = pre.std.at(pre.std.size() == 1 ? 0 : i);
    planes[i].convertTo(planes[i], CV_32F, 1.0 / sd, -mean / sd);
  }
}

}  // namespace eq
