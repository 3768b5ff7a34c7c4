#include "eq/score/features.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "eq/error.hpp"

namespace eq {
namespace {

// How a pixel of an axis shares itself among grid cells: n * overlap, an integer.
struct Share {
  int cell;
  long long weight;
};

// For an axis of `length` pixels split into `cells` cells, each pixel's shares.
std::vector<std::vector<Share>> grid_shares(int length, int cells) {
  std::vector<std::vector<Share>> shares(static_cast<std::size_t>(length));
  const long long l = length;
  const long long n = cells;
  for (long long x = 0; x < l; ++x) {
    // In units of 1 / (n * l): pixel x covers [x n, x n + n), cell j covers [j l, j l + l).
    const long long lo = x * n;
    const long long hi = lo + n;
    for (long long j = lo / l; j < n && j * l < hi; ++j) {
      const long long overlap = std::min(hi, (j + 1) * l) - std::max(lo, j * l);
      if (overlap > 0)
        shares[static_cast<std::size_t>(x)].push_back({static_cast<int>(j), overlap});
    }
  }
  return shares;
}

// Sums in sorted order, so that the result does not depend on the order of `values`.
double sorted_sum(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  double sum = 0.0;
  for (double v : values)
    sum += v;
  return sum;
}

void add_thumbnail(const cv::Mat& grey, int size, double* out) {
  const auto xs = grid_shares(grey.cols, size);
  const auto ys = grid_shares(grey.rows, size);
  const std::size_t n = static_cast<std::size_t>(size);
  std::vector<long long> sums(n * n, 0);
  std::vector<long long> row_sums(n);
  for (int y = 0; y < grey.rows; ++y) {
    std::fill(row_sums.begin(), row_sums.end(), 0);
    const int* row = grey.ptr<int>(y);
    for (int x = 0; x < grey.cols; ++x) {
      for (const Share& s : xs[static_cast<std::size_t>(x)])
        row_sums[static_cast<std::size_t>(s.cell)] += s.weight * row[x];
    }
    for (const Share& s : ys[static_cast<std::size_t>(y)]) {
      for (std::size_t j = 0; j < n; ++j)
        sums[static_cast<std::size_t>(s.cell) * n + j] += s.weight * row_sums[j];
    }
  }
  // Each cell's weights sum to cols * rows.
  const double area = double(grey.cols) * double(grey.rows);
  std::vector<double> means(n * n);
  for (std::size_t i = 0; i < means.size(); ++i)
    means[i] = double(sums[i]) / area;
  const double mean = sorted_sum(means) / double(means.size());
  std::vector<double> squares(means.size());
  for (std::size_t i = 0; i < means.size(); ++i)
    squares[i] = (means[i] - mean) * (means[i] - mean);
  const double deviation = std::sqrt(sorted_sum(squares) / double(means.size()));
  for (std::size_t i = 0; i < means.size(); ++i)
    out[i] = deviation > 0 ? (means[i] - mean) / deviation : 0.0;
}

// Bins a gradient (display-up components X = gx, Y = -gy) into one bin with twice its weight,
// or into two bins with its weight each (see the header). `tangents` holds tan(j pi / (4 n)),
// j = 1 .. n - 1, n = bins / 8 bins per octant.
template <typename Add>
void bin_gradient(long long gx, long long gy, int bins, const std::vector<double>& tangents,
                  Add&& add) {
  const long long X = gx;
  const long long Y = -gy;
  const long long ax = std::llabs(X);
  const long long ay = std::llabs(Y);
  const long long m = ax + ay;
  if (m == 0)
    return;
  const int n = bins / 8;
  auto sub_bin = [&](long long small, long long large) {
    int s = 0;
    for (double t : tangents) {
      if (double(small) > double(large) * t)
        ++s;
    }
    return s;
  };
  if (ay == 0 || ax == 0) {  // on an axis k (angle k pi / 2): between bins 2kn - 1 and 2kn
    const int k = ay == 0 ? (X > 0 ? 0 : 2) : (Y > 0 ? 1 : 3);
    add((2 * k * n + bins - 1) % bins, m);
    add(2 * k * n, m);
    return;
  }
  const int q = X > 0 ? (Y > 0 ? 0 : 3) : (Y > 0 ? 1 : 2);
  // The component along the quadrant's first axis and the one across it.
  const long long along = q % 2 == 0 ? ax : ay;
  const long long across = q % 2 == 0 ? ay : ax;
  if (along == across) {  // a diagonal: between the quadrant's two middle bins
    add(2 * q * n + n - 1, m);
    add(2 * q * n + n, m);
  } else if (across < along) {
    add(2 * q * n + sub_bin(across, along), 2 * m);
  } else {
    add((2 * q + 1) * n + (n - 1 - sub_bin(along, across)), 2 * m);
  }
}

void add_orientations(const cv::Mat& grey, int cells, int bins, double* out) {
  const auto xs = grid_shares(grey.cols, cells);
  const auto ys = grid_shares(grey.rows, cells);
  std::vector<double> tangents;
  for (int j = 1; j < bins / 8; ++j)
    tangents.push_back(std::tan(j * std::numbers::pi / (bins / 2.0)));
  cv::Mat padded;
  cv::copyMakeBorder(grey, padded, 1, 1, 1, 1, cv::BORDER_REPLICATE);
  const std::size_t c = static_cast<std::size_t>(cells);
  const std::size_t b = static_cast<std::size_t>(bins);
  std::vector<long long> counts(c * c * b, 0);
  std::vector<long long> row_counts(c * b);
  for (int y = 0; y < grey.rows; ++y) {
    std::fill(row_counts.begin(), row_counts.end(), 0);
    const int* above = padded.ptr<int>(y);
    const int* here = padded.ptr<int>(y + 1);
    const int* below = padded.ptr<int>(y + 2);
    for (int x = 0; x < grey.cols; ++x) {
      const long long gx = static_cast<long long>(here[x + 2]) - here[x];
      const long long gy = static_cast<long long>(below[x + 1]) - above[x + 1];
      bin_gradient(gx, gy, bins, tangents, [&](int bin, long long weight) {
        for (const Share& s : xs[static_cast<std::size_t>(x)])
          row_counts[static_cast<std::size_t>(s.cell) * b + static_cast<std::size_t>(bin)] +=
              s.weight * weight;
      });
    }
    for (const Share& s : ys[static_cast<std::size_t>(y)]) {
      long long* cell_row = &counts[static_cast<std::size_t>(s.cell) * c * b];
      for (std::size_t j = 0; j < c * b; ++j)
        cell_row[j] += s.weight * row_counts[j];
    }
  }
  long long total = 0;
  for (long long v : counts)
    total += v;
  const double scale = std::sqrt(double(counts.size()));
  for (std::size_t i = 0; i < counts.size(); ++i)
    out[i] = total > 0 ? std::sqrt(double(counts[i]) / double(total)) * scale : 0.0;
}

// The cell a grid point goes to under a signed permutation `a` (doubled centred coordinates).
int permuted_cell(const Eigen::Matrix2d& a, int n, int x, int y) {
  const Eigen::Vector2d d(2.0 * x - (n - 1), 2.0 * y - (n - 1));
  const Eigen::Vector2d t = a * d;
  const int px = static_cast<int>(std::lround((t.x() + (n - 1)) / 2.0));
  const int py = static_cast<int>(std::lround((t.y() + (n - 1)) / 2.0));
  return py * n + px;
}

// Where bin b goes under `a`: its centre direction turned, binned again.
std::vector<int> bin_map(const Eigen::Matrix2d& a, int bins) {
  std::vector<int> map(static_cast<std::size_t>(bins));
  const double width = 2.0 * std::numbers::pi / bins;
  for (int b = 0; b < bins; ++b) {
    const double phi = (b + 0.5) * width;
    const Eigen::Vector2d u(std::cos(phi), -std::sin(phi));  // pixel coordinates, y down
    const Eigen::Vector2d t = a * u;
    double turned = std::atan2(-t.y(), t.x());
    if (turned < 0)
      turned += 2.0 * std::numbers::pi;
    const long k = std::lround(turned / width - 0.5);
    map[static_cast<std::size_t>(b)] = static_cast<int>(((k % bins) + bins) % bins);
  }
  return map;
}

}  // namespace

void FeatureSpec::validate() const {
  if (thumbnail < 0 || thumbnail > kMaxGrid) {
    throw UsageError("the thumbnail size must be in [0, " + std::to_string(kMaxGrid) + "], not " +
                     std::to_string(thumbnail));
  }
  if (cells < 0 || cells > kMaxGrid) {
    throw UsageError("the number of orientation cells must be in [0, " + std::to_string(kMaxGrid) +
                     "], not " + std::to_string(cells));
  }
  if (thumbnail == 0 && cells == 0)
    throw UsageError("the thumbnail size and the orientation cells cannot both be 0");
  if (cells > 0 && (orientations < 8 || orientations > kMaxOrientations || orientations % 8 != 0)) {
    throw UsageError("the number of orientation bins must be a multiple of 8 in [8, " +
                     std::to_string(kMaxOrientations) + "], not " + std::to_string(orientations));
  }
}

nlohmann::json to_json(const FeatureSpec& spec) {
  return {
      {"thumbnail", spec.thumbnail}, {"cells", spec.cells}, {"orientations", spec.orientations}};
}

cv::Mat grey_levels(const cv::Mat& image) {
  check_actable(image);
  const int channels = image.channels();
  const int colours = channels == 2 || channels == 4 ? channels - 1 : channels;
  cv::Mat grey(image.size(), CV_32S);
  auto sum_rows = [&]<typename T>(T) {
    for (int y = 0; y < image.rows; ++y) {
      const T* row = image.ptr<T>(y);
      int* out = grey.ptr<int>(y);
      for (int x = 0; x < image.cols; ++x) {
        int v = 0;
        for (int ch = 0; ch < colours; ++ch)
          v += row[x * channels + ch];
        out[x] = v;
      }
    }
  };
  if (image.depth() == CV_8U) {
    sum_rows(static_cast<unsigned char>(0));
  } else if (image.depth() == CV_16U) {
    sum_rows(static_cast<unsigned short>(0));
  } else {
    cv::Mat sums(image.size(), CV_64F);
    double largest = 0.0;
    for (int y = 0; y < image.rows; ++y) {
      const float* row = image.ptr<float>(y);
      double* out = sums.ptr<double>(y);
      for (int x = 0; x < image.cols; ++x) {
        double v = 0.0;
        for (int ch = 0; ch < colours; ++ch)
          v += std::isfinite(row[x * channels + ch]) ? double(row[x * channels + ch]) : 0.0;
        out[x] = v;
        largest = std::max(largest, std::abs(v));
      }
    }
    const double scale = largest > 0 ? 65535.0 / largest : 0.0;
    for (int y = 0; y < image.rows; ++y) {
      const double* row = sums.ptr<double>(y);
      int* out = grey.ptr<int>(y);
      for (int x = 0; x < image.cols; ++x)
        out[x] = static_cast<int>(std::lround(row[x] * scale));
    }
  }
  return grey;
}

Eigen::VectorXd image_features(const cv::Mat& image, const FeatureSpec& spec) {
  const cv::Mat grey = grey_levels(image);
  Eigen::VectorXd features(spec.dimension());
  if (spec.thumbnail > 0)
    add_thumbnail(grey, spec.thumbnail, features.data());
  if (spec.cells > 0)
    add_orientations(grey, spec.cells, spec.orientations, features.data() + spec.thumbnail_size());
  return features;
}

std::vector<int> feature_permutation(const FeatureSpec& spec, const Group& group, int index) {
  if (!group.quarter_turn(index)) {
    throw Error("element " + std::to_string(index) + " of " + group.name() +
                " does not permute the pixel grid");
  }
  const Eigen::Matrix2d a = group.linear(index);
  std::vector<int> permutation(static_cast<std::size_t>(spec.dimension()));
  const int t = spec.thumbnail;
  for (int y = 0; y < t; ++y) {
    for (int x = 0; x < t; ++x)
      permutation[static_cast<std::size_t>(permuted_cell(a, t, x, y))] = y * t + x;
  }
  if (spec.cells > 0) {
    const int c = spec.cells;
    const int b = spec.orientations;
    const std::vector<int> bins = bin_map(a, b);
    for (int y = 0; y < c; ++y) {
      for (int x = 0; x < c; ++x) {
        const int to = permuted_cell(a, c, x, y);
        for (int k = 0; k < b; ++k) {
          permutation[static_cast<std::size_t>(spec.thumbnail_size() + to * b +
                                               bins[static_cast<std::size_t>(k)])] =
              spec.thumbnail_size() + (y * c + x) * b + k;
        }
      }
    }
  }
  return permutation;
}

Eigen::MatrixXd orbit_features(const Orbit& orbit, const FeatureSpec& spec) {
  Eigen::MatrixXd rows(orbit.size(), spec.dimension());
  const cv::Size canvas = orbit.canvas().size;
  std::optional<Eigen::VectorXd> base;
  for (int i = 0; i < orbit.size(); ++i) {
    // As in the moments scorer: a quarter turn of a non-square canvas crops, so it is measured.
    const bool permutes = orbit.geometry(i).exact && (canvas.width == canvas.height ||
                                                      orbit.group().quarter_turns(i) % 2 == 0);
    if (!permutes) {
      rows.row(i) = image_features(orbit.element(i), spec).transpose();
      continue;
    }
    if (!base)
      base = image_features(orbit.canvas_image(), spec);
    const std::vector<int> permutation = feature_permutation(spec, orbit.group(), i);
    for (int j = 0; j < spec.dimension(); ++j)
      rows(i, j) = (*base)[permutation[static_cast<std::size_t>(j)]];
  }
  return rows;
}

}  // namespace eq
