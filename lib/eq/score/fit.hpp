#pragma once
// Fitting the fitted scorer (fitted.hpp) from images assumed upright, with the canonicalization
// prior of Mondal et al. 2023: the scores of an upright image's orbit should pick the identity.
//
// For image n with orbit features Phi_n (|G| rows, one per element, features.hpp) the scores
// are s = Phi_n w, and the loss is the softmax cross-entropy with target element 0,
//     L(w) = (1 / N) sum_n [ log sum_i exp(s_i) - s_0 ] + (lambda / 2) |w|^2,
// a smooth convex function of w. It is minimized by Newton's method (exact Hessian, a Cholesky
// (LDLT) solve, Armijo backtracking from the full step) from w = 0, until the largest
// component of the gradient is below the tolerance or the iteration limit is reached. Every
// sum runs in a fixed order, so a fit of the same data with the same options gives the same
// weights bit for bit.
//
// A deterministic share of the images is held out: image k (0-based, in input order) is held
// out when the top 53 bits of splitmix64(seed + k) / 2^53 are below the held-out fraction. The
// report gives both parts' identity rates: the fraction of images whose identity score is
// strictly the largest of their orbit.

#include <Eigen/Dense>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

namespace eq {

// The features of the orbits of the training images, kept as floats (|G| x D per image),
// so that memory grows with the features, never with the images.
class TrainingSet {
 public:
  TrainingSet(int orbit_size, int dimension);
  // Appends one image's orbit features (orbit_size x dimension); throws eq::Error for another
  // shape or a value that is not finite.
  void add(const Eigen::MatrixXd& orbit_features);
  long images() const { return m_images; }
  int orbit_size() const { return m_orbit_size; }
  int dimension() const { return m_dimension; }
  // Image n's features, in double.
  Eigen::MatrixXd orbit(long image) const;

 private:
  int m_orbit_size;
  int m_dimension;
  long m_images = 0;
  std::vector<float> m_values;
};

// True when image `index` belongs to the held-out part (see above).
bool is_held_out(std::uint64_t seed, long index, double fraction);

// L(w) over `images` of `set` (see above). When `gradient` or `hessian` is given, it receives
// dL/dw or d^2L/dw^2.
double prior_loss(const TrainingSet& set, const std::vector<long>& images,
                  const Eigen::VectorXd& weights, double regularization,
                  Eigen::VectorXd* gradient = nullptr, Eigen::MatrixXd* hessian = nullptr);

// The fraction of `images` whose element-0 score is strictly the largest; NaN for no images.
double identity_rate(const TrainingSet& set, const std::vector<long>& images,
                     const Eigen::VectorXd& weights);

struct FitOptions {
  double regularization = 1e-4;  // lambda
  double held_out = 0.2;         // fraction of images held out, in [0, 1)
  std::uint64_t seed = 1;
  int max_iterations = 50;
  double tolerance = 1e-7;  // on the largest component of the gradient

  // Throws eq::UsageError naming the bad value.
  void validate() const;
};

struct FitResult {
  Eigen::VectorXd weights;
  long train_images = 0;
  long held_out_images = 0;
  double loss = 0.0;  // L(w) on the training part, regularization included
  int iterations = 0;
  bool converged = false;
  double train_identity_rate = 0.0;
  double held_out_identity_rate = 0.0;  // NaN when nothing is held out
};

// Fits the weights. Throws eq::Error when no image is left to train on.
FitResult fit_prior(const TrainingSet& set, const FitOptions& options);

// The report stored in the model and printed by eq-fit: sizes, options, loss and rates
// (a rate of no images is null).
nlohmann::json fit_report(const FitResult& result, const FitOptions& options);

}  // namespace eq
