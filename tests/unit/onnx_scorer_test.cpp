// ONNX scorers through the dnn plug-in, against torch's own outputs
// (tests/fixtures/onnx/make_fixtures.py wrote them with the networks), the exact permutation of
// a C4 group network's scores, batched against one-by-one, and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "eq/error.hpp"
#include "eq/score/dnn_plugin.hpp"
#include "eq/score/onnx.hpp"
#include "eq/score/scorer.hpp"
#include "io_support.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

using json = nlohmann::json;
using test::error_of;

std::string onnx_fixture(const std::string& name) {
  return test::source_dir() + "/tests/fixtures/onnx/" + name;
}

// not_equivariant.onnx is refused by the probe (eq/score/onnx.hpp): it runs unprobed.
OnnxScorer scorer_for(const std::string& name) {
  NetworkSettings settings;
  settings.probe = name != "not_equivariant";
  return OnnxScorer(NetworkFormat::onnx, onnx_fixture(name + ".onnx"), onnx_fixture(name + ".json"),
                    settings);
}

const json& onnx_torch_cases() {
  static const json cases = [] {
    std::ifstream in(onnx_fixture("torch_outputs.json"));
    return json::parse(in)["cases"];
  }();
  return cases;
}

// The crop of a case, as make_fixtures.py cut it.
cv::Mat onnx_case_image(const json& c) {
  const auto crop = c["crop"];
  return test::photo(c["photo"].get<std::string>())(cv::Rect(crop[0].get<int>(), crop[1].get<int>(),
                                                             crop[2].get<int>(),
                                                             crop[3].get<int>()))
      .clone();
}

class OnnxScorerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(dnn_plugin().loaded()) << dnn_plugin().problem;
    if (!test::have_skimage()) {
      GTEST_SKIP() << "python3-skimage's photographs are not installed";
    }
  }
};

// Reference networks: every orbit element's feature vector and score equal torch's to 1e-4,
// and the choice is torch's wherever torch's margin exceeds 1e-5.
void expect_reference_network_matches_torch(const std::string& name) {
  auto scorer = scorer_for(name);
  int compared = 0;
  for (const auto& c : onnx_torch_cases()) {
    SCOPED_TRACE(name + " on " + c["photo"].get<std::string>());
    const Orbit orbit(onnx_case_image(c), test::make_spec("C4"));
    std::vector<const cv::Mat*> images;
    for (int i = 0; i < 4; ++i) {
      images.push_back(&orbit.element(i));
    }
    const Tensor out = scorer.forward(images);
    const auto& want = c[name]["outputs"];
    ASSERT_EQ(out.shape[0], 4);
    ASSERT_EQ(out.elements(), static_cast<std::int64_t>(4 * want[0].size()));
    const auto per = static_cast<std::size_t>(out.elements() / 4);
    for (std::size_t i = 0; i < 4; ++i) {
      for (std::size_t k = 0; k < per; ++k) {
        EXPECT_NEAR(out.data[i * per + k], want[i][k].get<double>(), 1e-4) << i << "," << k;
        ++compared;
      }
    }
    const auto scores = scorer.score(orbit);
    std::vector<double> torch_scores = c[name]["scores"].get<std::vector<double>>();
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_NEAR(scores[i], torch_scores[i], 1e-4) << i;
    }
    auto sorted = torch_scores;
    std::sort(sorted.rbegin(), sorted.rend());
    if (sorted[0] - sorted[1] > 1e-5) {
      EXPECT_EQ(std::max_element(scores.begin(), scores.end()) - scores.begin(),
                std::max_element(torch_scores.begin(), torch_scores.end()) - torch_scores.begin());
    }
  }
  EXPECT_GT(compared, 100);
}

TEST_F(OnnxScorerTest, ReferenceCnnMatchesTorch) {
  expect_reference_network_matches_torch("reference_cnn");
}

// A network made elsewhere: BatchNorm, strides, two outputs of which "embedding" is read, BGR,
// a 48x40 input resized bilinearly from the square canvas, and a reference vector in a file.
TEST_F(OnnxScorerTest, AUserNetworkWithItsOwnReferenceAndPreProcessingMatchesTorch) {
  expect_reference_network_matches_torch("user_cnn");
}

TEST_F(OnnxScorerTest, GroupNetworksMatchTorchAndScoreByTheInverseElement) {
  for (const std::string name : {"c4_pooled", "not_equivariant"}) {
    auto scorer = scorer_for(name);
    for (const auto& c : onnx_torch_cases()) {
      SCOPED_TRACE(name + " on " + c["photo"].get<std::string>());
      const Orbit orbit(onnx_case_image(c), test::make_spec("C4"));
      const auto a = scorer.activations(orbit.canvas_image(), orbit.group());
      const auto want = c[name]["outputs"].get<std::vector<double>>();
      ASSERT_EQ(a.size(), 4u);
      for (std::size_t j = 0; j < 4; ++j) {
        EXPECT_NEAR(a[j], want[j], 1e-4);
      }
      const auto scores = scorer.score(orbit);
      const auto torch_scores = c[name]["scores"].get<std::vector<double>>();
      for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(scores[i], a[(4 - i) % 4]);  // s_i = a_{-i mod 4}
        EXPECT_NEAR(scores[i], torch_scores[i], 1e-4);
      }
    }
  }
}

TEST_F(OnnxScorerTest, UnpooledRegularFieldsMatchTorchAndPoolByMax) {
  auto scorer = scorer_for("c4_fields");
  for (const auto& c : onnx_torch_cases()) {
    SCOPED_TRACE(c["photo"].get<std::string>());
    const Orbit orbit(onnx_case_image(c), test::make_spec("C4"));
    const cv::Mat& image = orbit.canvas_image();
    const Tensor out = scorer.forward({&image});
    const auto& want = c["c4_fields"];
    ASSERT_EQ(out.shape, want["shape"].get<std::vector<std::int64_t>>());
    const auto sample = want["sample"].get<std::vector<double>>();
    for (std::size_t k = 0; k < sample.size(); ++k) {
      EXPECT_NEAR(out.data[k * 97], sample[k], 1e-4) << k;
    }
    // a_j = max over both fields (channels j and 4 + j) and all pixels.
    const auto channel_max = want["channel_max"].get<std::vector<double>>();
    const auto a = scorer.activations(image, orbit.group());
    for (std::size_t j = 0; j < 4; ++j) {
      EXPECT_NEAR(a[j], std::max(channel_max[j], channel_max[4 + j]), 1e-4);
    }
  }
}

// The C4 network is equivariant, so s(g_k . I)_i = s(I)_{(i + k) mod 4}, up to float
// round-off: the convolutions sum the same products in another order. Tolerance 1e-5 of the
// scores' scale (the largest seen is about 5e-6 at scores of about 10).
TEST_F(OnnxScorerTest, EquivariantNetworkScoresPermuteExactlyOnPhotosAndOddSizes) {
  const Group c4 = Group::parse("C4");
  for (const std::string name : {"c4_pooled", "c4_fields"}) {
    auto scorer = scorer_for(name);
    std::vector<cv::Mat> images;
    for (const auto& size : std::vector<cv::Size>{{1, 1}, {3, 5}, {2, 2}, {7, 7}, {225, 224}}) {
      images.push_back(test::photo_sized("chelsea.png", size));
    }
    images.push_back(test::photo_sized("camera.png", {33, 47}));
    images.push_back(test::photo_sized("astronaut.png", {96, 64}));
    for (const auto& image : images) {
      SCOPED_TRACE(name + " " + std::to_string(image.cols) + "x" + std::to_string(image.rows));
      const auto base = scorer.score(Orbit(image, test::make_spec("C4")));
      double scale = 0;
      for (const double s : base) {
        scale = std::max(scale, std::abs(s));
      }
      for (int k = 1; k < 4; ++k) {
        const cv::Mat turned = test::oracle_exact(image, c4, k);
        const auto scores = scorer.score(Orbit(turned, test::make_spec("C4")));
        for (int i = 0; i < 4; ++i) {
          EXPECT_NEAR(scores[static_cast<std::size_t>(i)],
                      base[static_cast<std::size_t>((i + k) % 4)], 1e-5 * (1 + scale))
              << "k=" << k << " i=" << i;
        }
      }
    }
  }
}

// ... and the non-equivariant network's do not: its scores move by far more than round-off.
TEST_F(OnnxScorerTest, TheNonEquivariantNetworkBreaksThePermutation) {
  auto scorer = scorer_for("not_equivariant");
  const cv::Mat image = test::photo_sized("astronaut.png", {40, 40});
  const auto base = scorer.score(Orbit(image, test::make_spec("C4")));
  const auto turned =
      scorer.score(Orbit(test::oracle_exact(image, Group::parse("C4"), 1), test::make_spec("C4")));
  double worst = 0;
  for (int i = 0; i < 4; ++i) {
    worst = std::max(worst, std::abs(turned[static_cast<std::size_t>(i)] -
                                     base[static_cast<std::size_t>((i + 1) % 4)]));
  }
  EXPECT_GT(worst, 1e-3);
}

TEST_F(OnnxScorerTest, BatchedEqualsOneByOne) {
  for (const std::string name : {"reference_cnn", "user_cnn"}) {
    auto scorer = scorer_for(name);
    const Orbit orbit(test::photo_sized("coffee.png", {50, 37}), test::make_spec("D4"));
    std::vector<const cv::Mat*> all;
    for (int i = 0; i < orbit.size(); ++i) {
      all.push_back(&orbit.element(i));
    }
    const Tensor batched = scorer.forward(all);
    ASSERT_EQ(batched.shape[0], 8);
    const auto per = static_cast<std::size_t>(batched.elements() / 8);
    for (std::size_t i = 0; i < 8; ++i) {
      const Tensor one = scorer.forward({all[i]});
      ASSERT_EQ(one.elements(), static_cast<std::int64_t>(per));
      for (std::size_t k = 0; k < per; ++k) {
        EXPECT_NEAR(one.data[k], batched.data[i * per + k], 1e-5) << name << " " << i;
      }
    }
  }
}

TEST_F(OnnxScorerTest, MakeScorerKnowsOnnxAndNamesTheModel) {
  auto scorer = make_scorer("onnx:" + onnx_fixture("reference_cnn.onnx"));
  EXPECT_EQ(scorer->name(), "onnx:" + onnx_fixture("reference_cnn.onnx"));
  auto named =
      make_scorer("onnx:" + onnx_fixture("c4_fields.onnx") + ":" + onnx_fixture("c4_fields.json"));
  const Orbit orbit(test::photo_sized("chelsea.png", {20, 20}), test::make_spec("C4"));
  EXPECT_EQ(named->score(orbit).size(), 4u);
}

// Writes a pre-processing file into a fresh folder and returns the folder.
std::string folder_with(const std::string& preprocessing) {
  const std::string dir = iotest::temp_dir();
  iotest::write_file(dir + "/p.json", preprocessing);
  return dir;
}

TEST_F(OnnxScorerTest, OutputsThatDoNotFitTheGroupAreRefusedWithExpectedAndGot) {
  const Orbit c4(test::photo_sized("chelsea.png", {12, 12}), test::make_spec("C4"));
  const Orbit c8(test::photo_sized("chelsea.png", {12, 12}), test::make_spec("C8"));
  const auto error = [&](const std::string& model, const std::string& pre, const Orbit& orbit) {
    const std::string dir = folder_with(pre);
    return error_of([&] { OnnxScorer(onnx_fixture(model), dir + "/p.json").score(orbit); });
  };
  const std::string ref = "'" + onnx_fixture("reference_cnn.onnx") + "'";
  EXPECT_EQ(error("reference_cnn.onnx", R"({"kind": "scalar", "channels": "rgb"})", c4),
            "the ONNX model " + ref +
                " gave an output of shape [4, 16] for a batch of 4 "
                "images; expected [4] or [4, 1] (one score per image)");
  EXPECT_EQ(error("reference_cnn.onnx", R"({"kind": "reference", "channels": "rgb",
                  "input_size": [32, 32], "reference": [1, 2, 3]})",
                  c4)
                .substr(0, 120),
            ("the ONNX model " + ref +
             " gave an output of shape [4, 16] for a batch of 4 "
             "images; expected [4, 3] (one feature vector per image, as long as the reference")
                .substr(0, 120));
  const std::string ne = "'" + onnx_fixture("not_equivariant.onnx") + "'";
  EXPECT_EQ(
      error("not_equivariant.onnx", R"({"kind": "group", "group": "C8", "channels": "rgb"})", c8),
      "the ONNX model " + ne +
          " gave an output of shape [1, 4] for one image of C8; "
          "expected [1, 8 * F] or [1, 8 * F, H, W] (F regular fields of 8 channels, "
          "field-major)");
  const std::string fields = "'" + onnx_fixture("c4_fields.onnx") + "'";
  EXPECT_EQ(error("c4_fields.onnx",
                  R"({"kind": "group", "group": "C4", "channels": "rgb", "fields": 3})", c4),
            "the ONNX model " + fields +
                " gave an output of shape [1, 8, 12, 12] for one image "
                "of C4; expected [1, 12] or [1, 12, H, W] (3 regular fields of 4 channels, "
                "field-major)");
  const std::string dir = folder_with(R"({"kind": "group", "group": "C4", "channels": "rgb"})");
  EXPECT_EQ(
      error_of([&] { OnnxScorer(onnx_fixture("c4_pooled.onnx"), dir + "/p.json").score(c8); }),
      "the ONNX model '" + onnx_fixture("c4_pooled.onnx") +
          "' was made for C4 (its "
          "pre-processing file '" +
          dir + "/p.json' says so), but the orbit is of C8; use -g C4");
}

TEST_F(OnnxScorerTest, ModelsThatCannotBeReadAreRefusedNamingTheFile) {
  const std::string dir = folder_with(R"({"kind": "scalar", "channels": "grey"})");
  iotest::write_file(dir + "/garbage.onnx", "this is not a network\n");
  const std::string garbage = error_of([&] { OnnxScorer(dir + "/garbage.onnx", dir + "/p.json"); });
  EXPECT_EQ(garbage.rfind("cannot read the ONNX model '" + dir + "/garbage.onnx': ", 0), 0u)
      << garbage;
  EXPECT_EQ(garbage.find('\n'), std::string::npos);
  const std::string missing = error_of([&] { OnnxScorer(dir + "/none.onnx", dir + "/p.json"); });
  EXPECT_EQ(missing.rfind("cannot read the ONNX model '" + dir + "/none.onnx': ", 0), 0u)
      << missing;
  // The pre-processing file is read first.
  EXPECT_EQ(error_of([&] { make_scorer("onnx:" + dir + "/none.onnx"); }),
            "cannot open the pre-processing file '" + dir + "/none.json'");
}

TEST(OnnxPlugin, WithoutThePluginANetworkIsAClearError) {
  const DnnPlugin none = load_dnn_plugin({"/nonexistent/a"});
  EXPECT_FALSE(none.loaded());
  EXPECT_EQ(error_of([&] { DnnNetwork("m.onnx", none); }),
            "cannot run the ONNX model 'm.onnx': the dnn plug-in eq_dnn.so was not found "
            "(searched: /nonexistent/a)");
  const std::string dir = iotest::temp_dir();
  iotest::write_file(dir + "/eq_dnn.so", "not a shared object");
  const DnnPlugin broken = load_dnn_plugin({dir});
  EXPECT_FALSE(broken.loaded());
  EXPECT_EQ(broken.problem.rfind("the dnn plug-in eq_dnn.so could not be loaded (", 0), 0u)
      << broken.problem;
}

}  // namespace
}  // namespace eq
