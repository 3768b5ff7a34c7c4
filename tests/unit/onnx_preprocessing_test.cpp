// The pre-processing files of ONNX scorers: strict parsing, and the network input against a
// plain loop written from the documented formula x = (v * scale - mean[c]) / std[c].
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "eq/error.hpp"
#include "eq/score/onnx.hpp"
#include "eq/score/onnx_preprocessing.hpp"
#include "io_support.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

using json = nlohmann::json;
using test::error_of;

OnnxPreprocessing parse_preprocessing(const std::string& text) {
  return parse_onnx_preprocessing(json::parse(text), "/m/p.json");
}
std::string parse_error(const std::string& text) {
  return error_of([&] { parse_preprocessing(text); });
}

TEST(OnnxPreprocessing, ReadsEveryKey) {
  const auto pre =
      parse_preprocessing(R"({"kind": "reference", "group": "D4", "input_size": [48, 40],
      "resize": "linear", "channels": "bgr", "scale": 0.5, "mean": [1, 2, 3], "std": 2,
      "layout": "nchw", "reference": [0, 1.5], "output": "embedding"})");
  EXPECT_EQ(pre.kind, OnnxKind::reference);
  ASSERT_TRUE(pre.group.has_value());
  EXPECT_EQ(pre.group->name(), "D4");
  EXPECT_EQ(pre.input_size, cv::Size(48, 40));
  EXPECT_EQ(pre.resize, cv::INTER_LINEAR);
  EXPECT_EQ(pre.channels, OnnxChannels::bgr);
  EXPECT_EQ(pre.scale, 0.5);
  EXPECT_EQ(pre.mean, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(pre.std, (std::vector<double>{2, 2, 2}));
  EXPECT_EQ(pre.reference, (std::vector<double>{0, 1.5}));
  EXPECT_EQ(pre.output, "embedding");
  const auto group = parse_preprocessing(R"({"kind": "group", "group": "C4", "channels": "gray",
      "fields": 3, "pool": "max"})");
  EXPECT_EQ(group.channels, OnnxChannels::grey);
  EXPECT_EQ(group.fields, 3);
  EXPECT_TRUE(group.pool_max);
  EXPECT_EQ(group.mean, std::vector<double>{0.0});
  EXPECT_EQ(group.std, std::vector<double>{1.0});
  EXPECT_FALSE(group.input_size.has_value());
  EXPECT_EQ(group.resize, cv::INTER_AREA);
}

TEST(OnnxPreprocessing, RefusesWhatItDoesNotUnderstandNamingTheKeyAndTheValue) {
  const std::string file = "the pre-processing file '/m/p.json'";
  EXPECT_EQ(parse_error(R"({"kind": "scalar", "channels": "rgb", "meen": 0})"),
            file + " has an unknown key 'meen' (did you mean 'mean'?)");
  EXPECT_EQ(parse_error(R"({"channels": "rgb"})"),
            file + ": \"kind\" is missing (reference, scalar or group)");
  EXPECT_EQ(parse_error(R"({"kind": "vector", "channels": "rgb"})"),
            file + ": \"kind\" must be one of reference, scalar, group, not 'vector'");
  EXPECT_EQ(parse_error(R"({"kind": "scalar", "channels": "rgba"})"),
            file +
                ": \"channels\" must be one of grey, gray, rgb, bgr, not 'rgba' (did you "
                "mean 'rgb'?)");
  EXPECT_EQ(parse_error(R"({"kind": "scalar", "channels": "rgb", "std": [1, 0, 1]})"),
            file + ": \"std\" must hold numbers > 0, not [1,0,1]");
  EXPECT_EQ(parse_error(R"({"kind": "scalar", "channels": "rgb", "mean": [1, 2]})"),
            file +
                ": \"mean\" must be a number or an array of 1 or 3 numbers (one per input "
                "channel), not [1,2]");
  EXPECT_EQ(parse_error(R"({"kind": "scalar", "channels": "grey", "input_size": [28]})"),
            file +
                ": \"input_size\" must be [width, height], two integers from 1 to 16384, "
                "not [28]");
  EXPECT_EQ(parse_error(R"({"kind": "scalar", "channels": "grey", "layout": "nhwc"})"),
            file + ": \"layout\" must be one of nchw, not 'nhwc' (did you mean 'nchw'?)");
  EXPECT_EQ(parse_error(R"({"kind": "reference", "channels": "grey"})"),
            file + ": \"reference\" is missing: a network of the \"reference\" kind needs it");
  EXPECT_EQ(parse_error(R"({"kind": "scalar", "channels": "grey", "reference": [1]})"),
            file + ": \"reference\" belongs to the \"reference\" kind only, not \"scalar\"");
  EXPECT_EQ(parse_error(R"({"kind": "reference", "channels": "grey", "reference": [0, 0]})"),
            file +
                ": \"reference\" must have at least one number that is not 0 (it has 2 "
                "numbers, all 0)");
  EXPECT_EQ(parse_error(R"({"kind": "group", "channels": "grey"})"),
            file +
                ": \"group\" is missing: a network of the \"group\" kind is made for one "
                "group");
  EXPECT_EQ(parse_error(R"({"kind": "group", "group": "C0", "channels": "grey"})"),
            file + ": \"group\" is wrong: " + error_of([] { Group::parse("C0"); }));
  EXPECT_EQ(parse_error(R"({"kind": "scalar", "channels": "grey", "fields": 2})"),
            file + ": \"fields\" belongs to the \"group\" kind only, not \"scalar\"");
  EXPECT_EQ(parse_error(R"({"kind": "group", "group": "C4", "channels": "grey", "fields": 0})"),
            file + ": \"fields\" must be an integer from 1 to 1048576, not 0");
  EXPECT_EQ(parse_error(R"([1, 2])"),
            "the pre-processing file '/m/p.json' must hold a JSON "
            "object, not [1,2]");
}

TEST(OnnxPreprocessing, ReadsReferenceVectorsFromFilesBesideIt) {
  const std::string dir = iotest::temp_dir();
  iotest::write_file(dir + "/r.txt", "1.5 -2\n3e-1,4\n");
  iotest::write_file(dir + "/r.json", "[0.25, 0.5]");
  iotest::write_file(dir + "/bad.txt", "1 two 3");
  const auto doc = [](const std::string& file) {
    return json{{"kind", "reference"}, {"channels", "grey"}, {"reference", file}};
  };
  EXPECT_EQ(parse_onnx_preprocessing(doc("r.txt"), dir + "/p.json").reference,
            (std::vector<double>{1.5, -2, 0.3, 4}));
  EXPECT_EQ(parse_onnx_preprocessing(doc("r.json"), dir + "/p.json").reference,
            (std::vector<double>{0.25, 0.5}));
  EXPECT_EQ(error_of([&] { parse_onnx_preprocessing(doc("bad.txt"), dir + "/p.json"); }),
            "the pre-processing file '" + dir + "/p.json': \"reference\" names '" + dir +
                "/bad.txt', which holds 'two', not a finite number");
  EXPECT_EQ(error_of([&] { parse_onnx_preprocessing(doc("none.txt"), dir + "/p.json"); }),
            "the pre-processing file '" + dir + "/p.json': \"reference\" names the file '" + dir +
                "/none.txt', which cannot be opened");
}

TEST(OnnxPreprocessing, FilesThatAreNotThereOrNotJsonAreRefused) {
  const std::string dir = iotest::temp_dir();
  iotest::write_file(dir + "/p.json", "{\"kind\": ");
  EXPECT_EQ(error_of([&] { read_onnx_preprocessing(dir + "/p.json"); }),
            "the pre-processing file '" + dir + "/p.json' is not valid JSON");
  EXPECT_EQ(error_of([&] { read_onnx_preprocessing(dir + "/none.json"); }),
            "cannot open the pre-processing file '" + dir + "/none.json'");
}

// The input of one image, from the formula, by plain loops over pixels and channels.
std::vector<float> oracle_input(const cv::Mat& rgb8, const std::vector<int>& order,
                                const std::vector<double>& mean, const std::vector<double>& std,
                                double scale) {
  std::vector<float> out;
  for (std::size_t c = 0; c < order.size(); ++c) {
    for (int y = 0; y < rgb8.rows; ++y) {
      for (int x = 0; x < rgb8.cols; ++x) {
        const double v = rgb8.ptr<unsigned char>(y)[x * rgb8.channels() + order[c]];
        out.push_back(static_cast<float>((v * scale - mean[c]) / std[c]));
      }
    }
  }
  return out;
}

TEST(OnnxPreprocessing, ChannelOrderScaleMeanAndStdFollowTheFormula) {
  const cv::Mat rgb = test::photo_sized("chelsea.png", {5, 3});
  ASSERT_EQ(rgb.type(), CV_8UC3);
  auto pre = parse_preprocessing(R"({"kind": "scalar", "channels": "bgr", "mean": [0.1, 0.2, 0.3],
                       "std": [0.5, 0.25, 2]})");
  std::vector<float> got(3 * 15);
  onnx_preprocess(rgb, pre, got.data());
  const auto want = oracle_input(rgb, {2, 1, 0}, pre.mean, pre.std, 1.0 / 255);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i], want[i], 1e-6) << i;
  }
  pre.channels = OnnxChannels::rgb;
  pre.scale = 2.0;
  onnx_preprocess(rgb, pre, got.data());
  const auto want_rgb = oracle_input(rgb, {0, 1, 2}, pre.mean, pre.std, 2.0);
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i], want_rgb[i], 1e-4) << i;
  }
  // 16-bit samples are scaled by 1/65535 by default: the same input as 8-bit x 257.
  pre.scale.reset();
  std::vector<float> from16(3 * 15);
  onnx_preprocess(test::to_u16(rgb), pre, from16.data());
  onnx_preprocess(rgb, pre, got.data());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(from16[i], got[i], 1e-6) << i;
  }
}

TEST(OnnxPreprocessing, GreyIsTheLumaOfColourAndColourRepeatsGrey) {
  const cv::Mat rgb = test::photo_sized("coffee.png", {3, 5});
  auto pre = parse_preprocessing(R"({"kind": "scalar", "channels": "grey"})");
  std::vector<float> got(15);
  onnx_preprocess(rgb, pre, got.data());
  for (int y = 0; y < 5; ++y) {
    for (int x = 0; x < 3; ++x) {
      const auto p = rgb.at<cv::Vec3b>(y, x);
      const double luma = (0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]) / 255;
      EXPECT_NEAR(got[static_cast<std::size_t>(y * 3 + x)], luma, 1e-5);
    }
  }
  // Alpha is dropped: RGBA gives what RGB gives.
  cv::Mat rgba;
  cv::cvtColor(rgb, rgba, cv::COLOR_RGB2RGBA);
  std::vector<float> from_rgba(15);
  onnx_preprocess(rgba, pre, from_rgba.data());
  EXPECT_EQ(from_rgba, got);
  // Grey fed to an rgb network: three equal planes.
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  pre = parse_preprocessing(R"({"kind": "scalar", "channels": "rgb"})");
  std::vector<float> planes(45);
  onnx_preprocess(grey, pre, planes.data());
  for (std::size_t i = 0; i < 15; ++i) {
    EXPECT_FLOAT_EQ(planes[i], grey.data[i] / 255.0f);
    EXPECT_EQ(planes[i + 15], planes[i]);
    EXPECT_EQ(planes[i + 30], planes[i]);
  }
}

TEST(OnnxPreprocessing, ResizesToTheDeclaredSize) {
  const cv::Mat rgb = test::photo_sized("astronaut.png", {64, 64});
  auto pre = parse_preprocessing(R"({"kind": "scalar", "channels": "rgb", "input_size": [32, 16],
                       "resize": "area"})");
  EXPECT_EQ(onnx_input_size(pre, {64, 64}), cv::Size(32, 16));
  std::vector<float> got(3 * 32 * 16);
  onnx_preprocess(rgb, pre, got.data());
  // INTER_AREA at a ratio of 2 x 4 is the mean of each 2 x 4 block.
  for (int c = 0; c < 3; ++c) {
    for (int y = 0; y < 16; ++y) {
      for (int x = 0; x < 32; ++x) {
        double sum = 0;
        for (int dy = 0; dy < 4; ++dy) {
          for (int dx = 0; dx < 2; ++dx) {
            sum += rgb.at<cv::Vec3b>(4 * y + dy, 2 * x + dx)[c];
          }
        }
        EXPECT_NEAR(got[static_cast<std::size_t>((c * 16 + y) * 32 + x)], sum / 8 / 255, 1e-5);
      }
    }
  }
  pre.input_size.reset();
  EXPECT_EQ(onnx_input_size(pre, {7, 9}), cv::Size(7, 9));
}

TEST(OnnxSpec, ThePreProcessingFileIsBesideTheModelUnlessNamed) {
  EXPECT_EQ(parse_onnx_spec("dir/m.onnx").model, "dir/m.onnx");
  EXPECT_EQ(parse_onnx_spec("dir/m.onnx").preprocessing, "dir/m.json");
  EXPECT_EQ(parse_onnx_spec("m").preprocessing, "m.json");
  EXPECT_EQ(parse_onnx_spec("a:b/m.onnx:x/p.json").model, "a:b/m.onnx");
  EXPECT_EQ(parse_onnx_spec("a:b/m.onnx:x/p.json").preprocessing, "x/p.json");
  EXPECT_EQ(error_of([] { parse_onnx_spec(""); }),
            "the scorer onnx: needs a model, as in onnx:MODEL.onnx");
  EXPECT_EQ(error_of([] { parse_onnx_spec(":p.json"); }),
            "the scorer onnx::p.json names no model before 'p.json'");
}

}  // namespace
}  // namespace eq
