// The fitted scorer's model file (lib/eq/score/fitted.hpp): round trip, strict refusal of bad
// models, and the scorer behind make_scorer("fitted:MODEL") keeping the properties of
// conventions section 4 on photographs.
#include <gtest/gtest.h>

#include <cstring>

#include "eq/canon.hpp"
#include "eq/record.hpp"
#include "eq/score/fitted.hpp"
#include "io_support.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

FittedModel sample_model(const FeatureSpec& features = {4, 2, 8}) {
  FittedModel model;
  model.group = Group::parse("D4");
  model.features = features;
  model.weights.resize(features.dimension());
  for (int i = 0; i < features.dimension(); ++i)
    model.weights[i] = std::sin(1.0 + i) / 3.0 + 1e-17 * i;  // awkward doubles
  model.training = {{"images", 10}, {"held_out_identity_rate", 0.9}};
  return model;
}

std::string model_file(const std::string& text) {
  static int count = 0;
  const std::string path = iotest::temp_dir() + "/model" + std::to_string(++count) + ".json";
  iotest::write_file(path, text);
  return path;
}

TEST(FittedModel, RoundTripKeepsEveryBit) {
  const FittedModel model = sample_model();
  const std::string path = iotest::temp_dir() + "/round.json";
  write_fitted_model(model, path);
  const FittedModel back = read_fitted_model(path);
  EXPECT_EQ(back.group, model.group);
  EXPECT_EQ(back.features, model.features);
  ASSERT_EQ(back.weights.size(), model.weights.size());
  EXPECT_EQ(std::memcmp(back.weights.data(), model.weights.data(),
                        sizeof(double) * static_cast<std::size_t>(model.weights.size())),
            0);
  EXPECT_EQ(back.training, model.training);
  const std::string again = iotest::temp_dir() + "/round2.json";
  write_fitted_model(back, again);
  EXPECT_EQ(iotest::read_file(again), iotest::read_file(path));
}

TEST(FittedModel, RefusesBadModels) {
  nlohmann::json good = to_json(sample_model());
  auto error_with = [&](const std::function<void(nlohmann::json&)>& change) {
    nlohmann::json doc = good;
    change(doc);
    const std::string path = model_file(doc.dump());
    const std::string message = test::error_of([&] { read_fitted_model(path); });
    const std::string prefix = "the model '" + path + "'";
    EXPECT_EQ(message.rfind(prefix, 0), 0u) << message;
    return message.substr(std::min(message.size(), prefix.size()));
  };
  EXPECT_EQ(error_with([](auto& d) { d.erase("weights"); }), " has no \"weights\"");
  EXPECT_EQ(error_with([](auto& d) { d["wieghts"] = 1; }),
            " has an unknown key \"wieghts\" (did you mean 'weights'?)");
  EXPECT_EQ(error_with([](auto& d) { d["format"] = "onnx"; }),
            " is not a fitted scorer model: \"format\" is \"onnx\", not \"eq-fitted-scorer\"");
  EXPECT_EQ(error_with([](auto& d) { d["version"] = 2; }),
            " has model version 2; this eq-tools reads version 1");
  EXPECT_EQ(error_with([](auto& d) { d["group"] = "C0"; }).substr(0, 2), ": ");
  EXPECT_EQ(error_with([](auto& d) { d["group"] = 4; }),
            ": \"group\" must be a string such as \"C4\", not 4");
  EXPECT_EQ(error_with([](auto& d) { d["features"]["orientations"] = 12; }),
            ": the number of orientation bins must be a multiple of 8 in [8, 64], not 12");
  EXPECT_EQ(error_with([](auto& d) { d["features"]["cells"] = 1.5; }),
            " \"features\": \"cells\" must be a small non-negative integer, not 1.5");
  EXPECT_EQ(error_with([](auto& d) { d["features"]["bins"] = 8; }),
            " \"features\" has an unknown key \"bins\"");
  EXPECT_EQ(error_with([](auto& d) { d["weights"].erase(0); }),
            " has 47 weights, but its features have 48 values");
  EXPECT_EQ(error_with([](auto& d) { d["weights"][3] = "x"; }),
            ": weight 3 is not a finite number: \"x\"");
  EXPECT_EQ(error_with([](auto& d) { d["training"] = 1; }),
            ": \"training\" must be an object, not 1");
  EXPECT_EQ(error_with([](auto& d) { d = nlohmann::json::array(); }), " is not a JSON object");

  const std::string broken = model_file("{\"format\": ");
  EXPECT_EQ(test::error_of([&] {
              read_fitted_model(broken);
            }).rfind("the model '" + broken + "' is not valid JSON: parse error", 0),
            0u);
  EXPECT_EQ(test::error_of([] { read_fitted_model("/nonexistent/m.json"); }),
            "cannot open the model '/nonexistent/m.json': No such file or directory");
  EXPECT_EQ(test::error_of([] { make_scorer("fitted:/nonexistent/m.json"); }),
            "cannot open the model '/nonexistent/m.json': No such file or directory");
}

// make_scorer("fitted:...") on photos: invariance of the canonical image (byte for byte) and
// consistency of g_est for every exact element, with a model whose weights favour no pose.
TEST(FittedModel, ScorerKeepsInvarianceAndConsistencyOnPhotos) {
  ASSERT_TRUE(test::have_skimage());
  const std::string path = iotest::temp_dir() + "/photo-model.json";
  write_fitted_model(sample_model({12, 4, 8}), path);
  auto scorer = make_scorer("fitted:" + path);
  EXPECT_EQ(scorer->name(), "fitted:" + path);
  for (const std::string group : {"C4", "D4"}) {
    const OrbitSpec spec = test::make_spec(group);
    for (const std::string& photo : test::photo_names()) {
      for (const cv::Size size : {cv::Size(225, 224), cv::Size(320, 160), cv::Size(3, 5)}) {
        const cv::Mat image = test::photo_sized(photo, size);
        const Orbit base(image, spec);
        const TransformRecord r = canonicalize(base, scorer->score(base), scorer->name(), 1e-9);
        const cv::Mat canonical = base.element(r.element).clone();
        for (int g = 0; g < spec.group.order(); ++g) {
          const Orbit turned(test::oracle_exact(image, spec.group, g), spec);
          const TransformRecord t =
              canonicalize(turned, scorer->score(turned), scorer->name(), 1e-9);
          EXPECT_TRUE(test::same_bytes(turned.element(t.element), canonical))
              << photo << " " << size << " " << group << " g=" << g;
          if (!r.ambiguous) {
            EXPECT_EQ(t.g_est(), spec.group.compose(g, r.g_est()))
                << photo << " " << size << " " << group << " g=" << g;
          }
        }
      }
    }
  }
}

TEST(FittedModel, CatalogueNamesTheFittedScorer) {
  bool found = false;
  for (const auto& [name, description] : scorer_catalogue())
    found = found || name == "fitted:MODEL";
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace eq
