// Fitting the fitted scorer (lib/eq/score/fit.hpp): the prior loss against closed forms and
// finite differences, the held-out split, determinism, and the identity rate on a synthetic
// set whose upright pose is known.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "eq/canon.hpp"
#include "eq/score/features.hpp"
#include "eq/score/fit.hpp"
#include "eq/score/fitted.hpp"
#include "io_support.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

TrainingSet random_set(int orbit, int dimension, int images, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  TrainingSet set(orbit, dimension);
  for (int n = 0; n < images; ++n) {
    Eigen::MatrixXd f(orbit, dimension);
    for (int i = 0; i < orbit; ++i)
      for (int j = 0; j < dimension; ++j)
        f(i, j) = static_cast<float>(normal(rng));  // floats, as the set stores them
    set.add(f);
  }
  return set;
}

std::vector<long> all_images(const TrainingSet& set) {
  std::vector<long> images;
  for (long n = 0; n < set.images(); ++n)
    images.push_back(n);
  return images;
}

// A 16x16 noisy image with a bright bar along its top: upright means "bar at the top".
cv::Mat upright_image(unsigned seed) {
  cv::Mat image = test::random_image(cv::Size(16, 16), CV_8UC1, seed);
  image = image / 3;
  std::mt19937 rng(seed);
  const int first = static_cast<int>(rng() % 3);
  image.rowRange(first, first + 3).setTo(cv::Scalar(static_cast<double>(200 + rng() % 50)));
  return image;
}

TrainingSet synthetic_set(const OrbitSpec& spec, const FeatureSpec& features, int images) {
  TrainingSet set(spec.group.order(), features.dimension());
  for (int n = 0; n < images; ++n)
    set.add(orbit_features(Orbit(upright_image(static_cast<unsigned>(n + 1)), spec), features));
  return set;
}

TEST(FittedFit, LossAtZeroIsLogOfTheOrbitSize) {
  const TrainingSet set = random_set(4, 5, 30, 1);
  EXPECT_NEAR(prior_loss(set, all_images(set), Eigen::VectorXd::Zero(5), 0.1), std::log(4.0),
              1e-15);
  const TrainingSet d4 = random_set(8, 3, 10, 2);
  EXPECT_NEAR(prior_loss(d4, all_images(d4), Eigen::VectorXd::Zero(3), 0.1), std::log(8.0), 1e-15);
}

TEST(FittedFit, LossMatchesAPlainLoop) {
  const TrainingSet set = random_set(4, 6, 25, 3);
  Eigen::VectorXd w(6);
  w << 0.3, -0.2, 0.5, 0.1, -0.7, 0.05;
  double want = 0.0;
  for (long n = 0; n < set.images(); ++n) {
    const Eigen::MatrixXd f = set.orbit(n);
    double sum = 0.0;
    for (int i = 0; i < 4; ++i)
      sum += std::exp(f.row(i).dot(w));
    want += -std::log(std::exp(f.row(0).dot(w)) / sum) / double(set.images());
  }
  want += 0.5 * 0.01 * w.squaredNorm();
  EXPECT_NEAR(prior_loss(set, all_images(set), w, 0.01), want, 1e-12);
}

// Gradient and Hessian against central differences, over more images than one block.
TEST(FittedFit, GradientAndHessianMatchFiniteDifferences) {
  const TrainingSet set = random_set(4, 7, 1100, 4);
  const std::vector<long> images = all_images(set);
  Eigen::VectorXd w(7);
  w << 0.4, -0.3, 0.2, 0.6, -0.1, 0.25, -0.5;
  const double lambda = 0.02;
  Eigen::VectorXd gradient;
  Eigen::MatrixXd hessian;
  prior_loss(set, images, w, lambda, &gradient, &hessian);
  const double h = 1e-5;
  for (int j = 0; j < 7; ++j) {
    Eigen::VectorXd up = w, down = w;
    up[j] += h;
    down[j] -= h;
    const double numeric =
        (prior_loss(set, images, up, lambda) - prior_loss(set, images, down, lambda)) / (2 * h);
    EXPECT_NEAR(gradient[j], numeric, 1e-7) << "component " << j;
    Eigen::VectorXd g_up, g_down;
    prior_loss(set, images, up, lambda, &g_up);
    prior_loss(set, images, down, lambda, &g_down);
    const Eigen::VectorXd column = (g_up - g_down) / (2 * h);
    for (int k = 0; k < 7; ++k)
      EXPECT_NEAR(hessian(k, j), column[k], 1e-7) << "entry " << k << "," << j;
  }
  EXPECT_LT((hessian - hessian.transpose()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(FittedFit, HeldOutSplitIsSeededAndHasItsFraction) {
  int held = 0, differ = 0;
  for (long k = 0; k < 20000; ++k) {
    held += is_held_out(1, k, 0.2);
    differ += is_held_out(1, k, 0.2) != is_held_out(2, k, 0.2);
    EXPECT_EQ(is_held_out(1, k, 0.2), is_held_out(1, k, 0.2));
    EXPECT_FALSE(is_held_out(1, k, 0.0));
  }
  EXPECT_NEAR(held / 20000.0, 0.2, 0.01);
  EXPECT_GT(differ, 4000);  // another seed, another split (2 * 0.2 * 0.8 expected: 6400)
}

// Upright = bar at the top: the fit must find it, on images it has not seen.
TEST(FittedFit, FitsTheUprightPoseOfASyntheticSet) {
  const OrbitSpec spec = test::make_spec("C4");
  const FeatureSpec features{8, 2, 8};
  const TrainingSet set = synthetic_set(spec, features, 300);
  FitOptions options;
  options.held_out = 0.25;
  const FitResult result = fit_prior(set, options);
  EXPECT_TRUE(result.converged);
  EXPECT_EQ(result.train_images + result.held_out_images, 300);
  EXPECT_GT(result.held_out_images, 50);
  EXPECT_LT(result.loss, 0.2);
  EXPECT_GE(result.train_identity_rate, 0.99);
  EXPECT_GE(result.held_out_identity_rate, 0.97);

  // Fresh images turned by g: the scorer's g_est is g.
  FittedModel model;
  model.features = features;
  model.weights = result.weights;
  FittedScorer scorer(model, "fitted:test");
  int right = 0, total = 0;
  for (unsigned seed = 1000; seed < 1050; ++seed) {
    const cv::Mat image = upright_image(seed);
    for (int g = 0; g < 4; ++g) {
      const Orbit orbit(test::oracle_exact(image, spec.group, g), spec);
      const TransformRecord r = canonicalize(orbit, scorer.score(orbit), scorer.name(), 1e-9);
      right += r.g_est() == g;
      ++total;
    }
  }
  EXPECT_GE(right, total * 97 / 100) << right << " of " << total;
}

TEST(FittedFit, TwoFitsGiveByteIdenticalModels) {
  const OrbitSpec spec = test::make_spec("D4");
  const FeatureSpec features{6, 2, 16};
  FitOptions options;
  options.seed = 9;
  std::string texts[2];
  for (std::string& text : texts) {
    const TrainingSet set = synthetic_set(spec, features, 80);
    const FitResult result = fit_prior(set, options);
    FittedModel model;
    model.group = spec.group;
    model.features = features;
    model.weights = result.weights;
    model.training = fit_report(result, options);
    const std::string path = iotest::temp_dir() + "/model.json";
    write_fitted_model(model, path);
    text = iotest::read_file(path);
  }
  EXPECT_EQ(texts[0], texts[1]);
  EXPECT_NE(texts[0].find("\"held_out_identity_rate\""), std::string::npos);
}

TEST(FittedFit, RefusesBadOptionsAndEmptySets) {
  const TrainingSet set = random_set(4, 3, 5, 5);
  FitOptions options;
  options.regularization = 0;
  EXPECT_EQ(test::error_of([&] { fit_prior(set, options); }),
            "the regularization must be a finite number > 0, not 0.000000");
  options = {};
  options.held_out = 1.0;
  EXPECT_EQ(test::error_of([&] { fit_prior(set, options); }),
            "the held-out fraction must be in [0, 1), not 1.000000");
  options = {};
  const TrainingSet empty(4, 3);
  EXPECT_EQ(test::error_of([&] { fit_prior(empty, options); }),
            "no image to train on (0 read, 0 held out)");
  TrainingSet small(4, 3);
  EXPECT_EQ(test::error_of([&] { small.add(Eigen::MatrixXd::Zero(8, 3)); }),
            "orbit features of 8x3 do not fit a training set of 4x3");
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(4, 3);
  bad(1, 1) = std::nan("");
  EXPECT_EQ(test::error_of([&] { small.add(bad); }), "image 1 has features that are not finite");
}

}  // namespace
}  // namespace eq
