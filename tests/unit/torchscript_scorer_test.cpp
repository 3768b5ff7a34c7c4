// TorchScript scorers through the TorchScript plug-in, against torch's own outputs
// (tests/fixtures/torchscript/make_fixtures.py wrote them with the networks); the probe, which
// passes the exactly equivariant networks and refuses the broken ones; and the tie floor of float
// scorers. Skipped when the plug-in was not built (no libtorch-dev, or the sanitizer build).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "eq/canon.hpp"
#include "eq/error.hpp"
#include "eq/score/moments.hpp"
#include "eq/score/onnx.hpp"
#include "eq/score/torch_plugin.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

using json = nlohmann::json;
using test::error_of;

std::string torch_fixture(const std::string& name) {
  return test::source_dir() + "/tests/fixtures/torchscript/" + name;
}

OnnxScorer torch_scorer(const std::string& name, const std::string& pre = "",
                        NetworkSettings settings = {}) {
  return OnnxScorer(NetworkFormat::torchscript, torch_fixture(name + ".pt"),
                    torch_fixture((pre.empty() ? name : pre) + ".json"), settings);
}

const json& torchscript_torch_cases() {
  static const json cases = [] {
    std::ifstream in(torch_fixture("torch_outputs.json"));
    return json::parse(in)["cases"];
  }();
  return cases;
}

cv::Mat torch_case_image(const json& c) {
  const auto crop = c["crop"];
  return test::photo(c["photo"].get<std::string>())(cv::Rect(crop[0].get<int>(), crop[1].get<int>(),
                                                             crop[2].get<int>(),
                                                             crop[3].get<int>()))
      .clone();
}

// |x - y| within 1e-4 of the larger magnitude (and 1e-6 absolute near zero).
void expect_relative(double x, double y, const std::string& what) {
  EXPECT_LE(std::abs(x - y), 1e-4 * std::max(std::abs(x), std::abs(y)) + 1e-6)
      << what << ": " << x << " vs torch's " << y;
}

class TorchScriptScorerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!torch_plugin().loaded()) {
      GTEST_SKIP() << torch_plugin().problem;
    }
    if (!test::have_skimage()) {
      GTEST_SKIP() << "python3-skimage's photographs are not installed";
    }
  }
};

TEST_F(TorchScriptScorerTest, GroupNetworksMatchTorchWithinOneInTenThousand) {
  for (const std::string name : {"c4_sym", "d4_sym"}) {
    auto scorer = torch_scorer(name);
    const std::string group = name == "c4_sym" ? "C4" : "D4";
    for (const auto& c : torchscript_torch_cases()) {
      SCOPED_TRACE(name + " on " + c["photo"].get<std::string>());
      const Orbit orbit(torch_case_image(c), test::make_spec(group));
      const auto a = scorer.activations(orbit.canvas_image(), orbit.group());
      const auto want = c[name].get<std::vector<double>>();
      ASSERT_EQ(a.size(), want.size());
      for (std::size_t j = 0; j < a.size(); ++j) {
        expect_relative(a[j], want[j], "a_" + std::to_string(j));
      }
      const auto scores = scorer.score(orbit);
      for (int i = 0; i < orbit.size(); ++i) {  // s_i = a_{i^-1}
        EXPECT_EQ(scores[static_cast<std::size_t>(i)],
                  a[static_cast<std::size_t>(orbit.group().inverse(i))]);
      }
    }
  }
}

TEST_F(TorchScriptScorerTest, ReferenceNetworkMatchesTorchOnTheBatchedOrbit) {
  auto scorer = torch_scorer("reference_cnn");
  for (const auto& c : torchscript_torch_cases()) {
    SCOPED_TRACE(c["photo"].get<std::string>());
    const Orbit orbit(torch_case_image(c), test::make_spec("C4"));
    std::vector<const cv::Mat*> images;
    for (int i = 0; i < 4; ++i) {
      images.push_back(&orbit.element(i));
    }
    const Tensor out = scorer.forward(images);
    const auto& want = c["reference_cnn"];
    ASSERT_EQ(out.shape, (std::vector<std::int64_t>{4, 16}));
    for (std::size_t i = 0; i < 4; ++i) {
      for (std::size_t k = 0; k < 16; ++k) {
        expect_relative(out.data[i * 16 + k], want[i][k].get<double>(),
                        std::to_string(i) + "," + std::to_string(k));
      }
    }
  }
}

// The probe passes exactly equivariant networks on odd and even canvases of every image type.
TEST_F(TorchScriptScorerTest, TheProbePassesExactNetworks) {
  for (const auto& [name, group] :
       std::vector<std::pair<std::string, std::string>>{{"c4_sym", "C4"}, {"d4_sym", "D4"}}) {
    auto scorer = torch_scorer(name);
    for (const cv::Size size :
         {cv::Size(1, 1), cv::Size(7, 7), cv::Size(33, 47), cv::Size(64, 64)}) {
      for (const int type : {CV_8UC1, CV_8UC3, CV_16UC4, CV_32FC1}) {
        const Orbit orbit(probe_image(size, type), test::make_spec(group));
        EXPECT_NO_THROW(scorer.score(orbit)) << name << " " << size << " type " << type;
      }
    }
  }
  auto reference = torch_scorer("reference_cnn");
  EXPECT_NO_THROW(reference.score(Orbit(probe_image({40, 30}, CV_8UC3), test::make_spec("C8"))));
}

TEST_F(TorchScriptScorerTest, TheProbeRefusesBrokenNetworksWithTheDeviationAndAHint) {
  const Orbit orbit(probe_image({30, 30}, CV_8UC3), test::make_spec("C4"));
  auto reversed = torch_scorer("c4_reversed");
  const std::string r = error_of([&] { reversed.score(orbit); });
  EXPECT_NE(r.find("the TorchScript model '" + torch_fixture("c4_reversed.pt") +
                   "' is not equivariant on the probe image at 30x30"),
            std::string::npos)
      << r;
  EXPECT_NE(r.find("move the other way round"), std::string::npos) << r;
  EXPECT_NE(r.find("--no-probe"), std::string::npos) << r;

  auto nonsquare = torch_scorer("c4_sym", "c4_nonsquare");
  const std::string n = error_of([&] { nonsquare.score(orbit); });
  EXPECT_NE(n.find("its input_size [48, 32] is not square"), std::string::npos) << n;
  // ... and a network that runs on it is measured too.
  OnnxScorer resized(NetworkFormat::onnx,
                     test::source_dir() + "/tests/fixtures/onnx/c4_pooled.onnx",
                     torch_fixture("c4_nonsquare.json"));
  const std::string rs = error_of([&] { resized.score(orbit); });
  EXPECT_NE(rs.find("differ from the probe's permuted ones by"), std::string::npos) << rs;
  EXPECT_NE(rs.find("its input_size [48, 32] is not square"), std::string::npos) << rs;

  OnnxScorer reducemean(NetworkFormat::onnx, torch_fixture("c4_reducemean.onnx"),
                        torch_fixture("c4_reducemean.json"));
  const std::string m = error_of([&] { reducemean.score(orbit); });
  EXPECT_NE(
      m.find("the ONNX model '" + torch_fixture("c4_reducemean.onnx") + "' is not equivariant"),
      std::string::npos)
      << m;
  EXPECT_NE(m.find("a mean over H and W"), std::string::npos) << m;

  // Without the probe the scores come, wrong as they are.
  NetworkSettings trusting;
  trusting.probe = false;
  auto unprobed = torch_scorer("c4_reversed", "", trusting);
  EXPECT_EQ(unprobed.score(orbit).size(), 4u);
}

// An independent check of what the probe refuses: c4_reversed's scores of a turned image are
// not its scores permuted, by far more than round-off.
TEST_F(TorchScriptScorerTest, TheReversedNetworkBreaksThePermutation) {
  NetworkSettings trusting;
  trusting.probe = false;
  auto scorer = torch_scorer("c4_reversed", "", trusting);
  const cv::Mat image = test::photo_sized("astronaut.png", {40, 40});
  const auto base = scorer.score(Orbit(image, test::make_spec("C4")));
  const auto turned =
      scorer.score(Orbit(test::oracle_exact(image, Group::parse("C4"), 1), test::make_spec("C4")));
  double worst = 0, scale = 0;
  for (int i = 0; i < 4; ++i) {
    worst = std::max(worst, std::abs(turned[static_cast<std::size_t>(i)] -
                                     base[static_cast<std::size_t>((i + 1) % 4)]));
    scale = std::max(scale, std::abs(base[static_cast<std::size_t>(i)]));
  }
  EXPECT_GT(worst, 1e-3 * scale);
}

// Ties: on a blank frame the group network's activations differ only by float round-off, which
// the scale-relative floor absorbs; the built-in moments scorer keeps a floor of 0.
TEST_F(TorchScriptScorerTest, FloatScoresTieWithinTheirFloorExactScorersDoNot) {
  auto scorer = torch_scorer("c4_sym");
  const Orbit blank(cv::Mat(64, 64, CV_8UC3, cv::Scalar::all(0)), test::make_spec("C4"));
  const auto scores = scorer.score(blank);
  double scale = 0;
  for (const double s : scores) {
    scale = std::max(scale, std::abs(s));
  }
  const double floor = scorer.tie_floor(scores);
  // 4 ulps * sqrt(M) of the largest score, M = 3 * 64 * 64 input values + 1 pooled output.
  EXPECT_DOUBLE_EQ(floor, 4.0 / double(1 << 23) * std::sqrt(3.0 * 64 * 64 + 1) * scale);
  const TransformRecord record = canonicalize(blank, scores, scorer, kDefaultTieTolerance);
  EXPECT_TRUE(record.ambiguous);
  EXPECT_EQ(record.element, 0);
  EXPECT_DOUBLE_EQ(record.tie_tolerance, std::max(kDefaultTieTolerance, floor));

  MomentsScorer moments;
  EXPECT_EQ(moments.tie_floor({1.0, 2.0, 3.0, 4.0}), 0.0);
  const TransformRecord exact =
      canonicalize(blank, moments.score(blank), moments, kDefaultTieTolerance);
  EXPECT_EQ(exact.tie_tolerance, kDefaultTieTolerance);
}

TEST_F(TorchScriptScorerTest, DevicesAndFilesAreRefusedInOneLine) {
  NetworkSettings cuda;
  cuda.device = "cuda";
  const std::string e = error_of([&] { torch_scorer("c4_sym", "", cuda); });
  EXPECT_EQ(e, "cannot read the TorchScript model '" + torch_fixture("c4_sym.pt") +
                   "': device 'cuda': this libtorch was built without CUDA; use --device cpu");
  const std::string missing = error_of([&] {
    OnnxScorer(NetworkFormat::torchscript, torch_fixture("none.pt"), torch_fixture("c4_sym.json"));
  });
  EXPECT_EQ(missing.find("cannot read the TorchScript model '" + torch_fixture("none.pt") + "': "),
            0u)
      << missing;
  EXPECT_EQ(missing.find('\n'), std::string::npos) << missing;
}

}  // namespace
}  // namespace eq
