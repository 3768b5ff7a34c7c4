#include "eq/score/fit.hpp"

#include <cmath>
#include <limits>

#include "eq/error.hpp"

namespace eq {
namespace {

// Images per block of the loss: big enough for fast matrix products, small enough to stay in
// cache-friendly memory.
constexpr long kBlockImages = 512;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::vector<long> split(long images, const FitOptions& options, bool held_out) {
  std::vector<long> part;
  for (long k = 0; k < images; ++k) {
    if (is_held_out(options.seed, k, options.held_out) == held_out)
      part.push_back(k);
  }
  return part;
}

}  // namespace

TrainingSet::TrainingSet(int orbit_size, int dimension)
    : m_orbit_size(orbit_size), m_dimension(dimension) {}

void TrainingSet::add(const Eigen::MatrixXd& features) {
  if (features.rows() != m_orbit_size || features.cols() != m_dimension) {
    throw Error("orbit features of " + std::to_string(features.rows()) + "x" +
                std::to_string(features.cols()) + " do not fit a training set of " +
                std::to_string(m_orbit_size) + "x" + std::to_string(m_dimension));
  }
  if (!features.allFinite())
    throw Error("image " + std::to_string(m_images + 1) + " has features that are not finite");
  for (Eigen::Index i = 0; i < features.rows(); ++i) {
    for (Eigen::Index j = 0; j < features.cols(); ++j)
      m_values.push_back(static_cast<float>(features(i, j)));
  }
  ++m_images;
}

Eigen::MatrixXd TrainingSet::orbit(long image) const {
  const std::size_t size = static_cast<std::size_t>(m_orbit_size) * m_dimension;
  const float* first = m_values.data() + static_cast<std::size_t>(image) * size;
  return Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
             first, m_orbit_size, m_dimension)
      .cast<double>();
}

bool is_held_out(std::uint64_t seed, long index, double fraction) {
  const std::uint64_t bits = splitmix64(seed + static_cast<std::uint64_t>(index)) >> 11;
  return static_cast<double>(bits) / 9007199254740992.0 < fraction;  // 2^53
}

double prior_loss(const TrainingSet& set, const std::vector<long>& images,
                  const Eigen::VectorXd& weights, double regularization, Eigen::VectorXd* gradient,
                  Eigen::MatrixXd* hessian) {
  const int g = set.orbit_size();
  const int d = set.dimension();
  double total = 0.0;
  if (gradient)
    gradient->setZero(d);
  if (hessian)
    hessian->setZero(d, d);
  const long n = static_cast<long>(images.size());
  Eigen::MatrixXd block;
  Eigen::VectorXd probabilities;
  Eigen::MatrixXd means;
  for (long first = 0; first < n; first += kBlockImages) {
    const long count = std::min(kBlockImages, n - first);
    block.resize(count * g, d);
    for (long k = 0; k < count; ++k)
      block.middleRows(k * g, g) = set.orbit(images[static_cast<std::size_t>(first + k)]);
    const Eigen::VectorXd scores = block * weights;
    probabilities.resize(count * g);
    means.resize(count, d);
    for (long k = 0; k < count; ++k) {
      const auto s = scores.segment(k * g, g);
      const double top = s.maxCoeff();
      const Eigen::VectorXd e = (s.array() - top).exp();
      const double sum = e.sum();
      total += top + std::log(sum) - s[0];
      probabilities.segment(k * g, g) = e / sum;
    }
    if (!gradient && !hessian)
      continue;
    // means row k: Phi_k^T p_k, the probability-weighted mean of image k's feature rows.
    for (long k = 0; k < count; ++k) {
      means.row(k) = probabilities.segment(k * g, g).transpose() * block.middleRows(k * g, g);
    }
    if (gradient) {
      *gradient += means.colwise().sum().transpose();
      for (long k = 0; k < count; ++k)
        *gradient -= block.row(k * g).transpose();
    }
    if (hessian) {
      const Eigen::MatrixXd weighted = probabilities.cwiseSqrt().asDiagonal() * block;
      hessian->selfadjointView<Eigen::Lower>().rankUpdate(weighted.transpose());
      hessian->selfadjointView<Eigen::Lower>().rankUpdate(means.transpose(), -1.0);
    }
  }
  const double scale = n > 0 ? 1.0 / double(n) : 0.0;
  double loss = total * scale + 0.5 * regularization * weights.squaredNorm();
  if (gradient)
    *gradient = *gradient * scale + regularization * weights;
  if (hessian) {
    Eigen::MatrixXd full = hessian->selfadjointView<Eigen::Lower>();
    *hessian = full * scale;
    hessian->diagonal().array() += regularization;
  }
  return loss;
}

double identity_rate(const TrainingSet& set, const std::vector<long>& images,
                     const Eigen::VectorXd& weights) {
  if (images.empty())
    return std::numeric_limits<double>::quiet_NaN();
  long hits = 0;
  for (long image : images) {
    const Eigen::VectorXd s = set.orbit(image) * weights;
    bool best = true;
    for (Eigen::Index i = 1; i < s.size(); ++i)
      best = best && s[0] > s[i];
    hits += best ? 1 : 0;
  }
  return double(hits) / double(images.size());
}

void FitOptions::validate() const {
  if (!(regularization > 0) || !std::isfinite(regularization)) {
    throw UsageError("the regularization must be a finite number > 0, not " +
                     std::to_string(regularization));
  }
  if (!(held_out >= 0 && held_out < 1))
    throw UsageError("the held-out fraction must be in [0, 1), not " + std::to_string(held_out));
  if (max_iterations < 1)
    throw UsageError("the iterations must be at least 1, not " + std::to_string(max_iterations));
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw UsageError("the tolerance must be a finite number > 0, not " + std::to_string(tolerance));
}

FitResult fit_prior(const TrainingSet& set, const FitOptions& options) {
  options.validate();
  const std::vector<long> train = split(set.images(), options, false);
  const std::vector<long> held_out = split(set.images(), options, true);
  if (train.empty()) {
    throw Error("no image to train on (" + std::to_string(set.images()) + " read, " +
                std::to_string(held_out.size()) + " held out)");
  }
  FitResult result;
  result.train_images = static_cast<long>(train.size());
  result.held_out_images = static_cast<long>(held_out.size());
  Eigen::VectorXd w = Eigen::VectorXd::Zero(set.dimension());
  Eigen::VectorXd gradient;
  Eigen::MatrixXd hessian;
  double loss = prior_loss(set, train, w, options.regularization, &gradient, &hessian);
  for (result.iterations = 0; result.iterations < options.max_iterations;) {
    if (gradient.lpNorm<Eigen::Infinity>() < options.tolerance) {
      result.converged = true;
      break;
    }
    const Eigen::VectorXd step = -hessian.ldlt().solve(gradient);
    const double slope = gradient.dot(step);
    double t = 1.0;
    Eigen::VectorXd next = w + step;
    double next_loss = prior_loss(set, train, next, options.regularization);
    while (next_loss > loss + 1e-4 * t * slope && t > 1e-12) {
      t /= 2;
      next = w + t * step;
      next_loss = prior_loss(set, train, next, options.regularization);
    }
    ++result.iterations;
    if (!(next_loss < loss))  // no further progress within double precision
      break;
    w = next;
    loss = prior_loss(set, train, w, options.regularization, &gradient, &hessian);
  }
  if (!result.converged && gradient.lpNorm<Eigen::Infinity>() < options.tolerance)
    result.converged = true;
  result.weights = w;
  result.loss = loss;
  result.train_identity_rate = identity_rate(set, train, w);
  result.held_out_identity_rate = identity_rate(set, held_out, w);
  return result;
}

nlohmann::json fit_report(const FitResult& result, const FitOptions& options) {
  auto rate = [](double r) { return std::isnan(r) ? nlohmann::json(nullptr) : nlohmann::json(r); };
  return {{"images", result.train_images + result.held_out_images},
          {"train_images", result.train_images},
          {"held_out_images", result.held_out_images},
          {"held_out_fraction", options.held_out},
          {"seed", options.seed},
          {"regularization", options.regularization},
          {"iterations", result.iterations},
          {"converged", result.converged},
          {"loss", result.loss},
          {"train_identity_rate", rate(result.train_identity_rate)},
          {"held_out_identity_rate", rate(result.held_out_identity_rate)}};
}

}  // namespace eq
