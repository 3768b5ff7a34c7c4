#include "eq/score/moments.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "eq/error.hpp"

namespace eq {
namespace {

// Exact sums: a 16-bit, 4-channel image of 2^28 pixels overflows 64 bits.
__extension__ typedef __int128 Wide;

// Sums of one row in exact integers: the row's mass and first moments along x.
template <typename T>
void accumulate_integer(const cv::Mat& image, Wide& mass, Wide& mx, Wide& my) {
  const int channels = image.channels();
  const long long w2 = image.cols - 1;
  const long long h2 = image.rows - 1;
  for (int y = 0; y < image.rows; ++y) {
    const T* row = image.ptr<T>(y);
    long long row_mass = 0;
    long long row_mx = 0;
    for (int x = 0; x < image.cols; ++x) {
      long long v = 0;
      for (int c = 0; c < channels; ++c)
        v += row[x * channels + c];
      row_mass += v;
      row_mx += v * (2LL * x - w2);
    }
    mass += row_mass;
    mx += row_mx;
    my += static_cast<Wide>(row_mass) * (2LL * y - h2);
  }
}

// The same sums for 8- and 16-bit images, from column and row sums: with C(x) the sum of
// column x's samples and R(y) the sum of row y's, mass = sum R(y), mx = sum (2x - w2) C(x)
// and my = sum (2y - h2) R(y), the same exact integers in another order. Every pixel costs two
// additions of a contiguous row of samples (into the per-sample column sums and the row's
// sum), which the compiler vectorizes; the generic loop above took 10 instructions a byte.
template <typename T, typename Column>
__attribute__((optimize("O3"))) void accumulate_columns(const cv::Mat& image, Wide& mass, Wide& mx,
                                                        Wide& my) {
  const int channels = image.channels();
  const std::size_t samples = static_cast<std::size_t>(image.cols) * channels;
  std::vector<Column> columns(samples, 0);
  const long long h2 = image.rows - 1;
  for (int y = 0; y < image.rows; ++y) {
    const T* row = image.ptr<T>(y);
    Column row_mass = 0;  // at most the largest sample times the samples of a row
    for (std::size_t i = 0; i < samples; ++i) {
      columns[i] += row[i];
      row_mass += row[i];
    }
    mass += static_cast<Wide>(row_mass);
    my += static_cast<Wide>(row_mass) * (2LL * y - h2);
  }
  const long long w2 = image.cols - 1;
  for (int x = 0; x < image.cols; ++x) {
    unsigned long long column = 0;
    for (int c = 0; c < channels; ++c)
      column += columns[static_cast<std::size_t>(x) * channels + c];
    mx += static_cast<Wide>(column) * (2LL * x - w2);
  }
}

// Float images: each value quantized to 2^24 levels of the largest magnitude, NaN as 0.
void accumulate_float(const cv::Mat& image, Wide& mass, Wide& mx, Wide& my) {
  double largest = 0.0;
  const int n = image.cols * image.channels();
  for (int y = 0; y < image.rows; ++y) {
    const float* row = image.ptr<float>(y);
    for (int i = 0; i < n; ++i) {
      if (std::isfinite(row[i]))
        largest = std::max(largest, double(std::abs(row[i])));
    }
  }
  if (largest == 0.0)
    return;
  const double scale = double(1 << 24) / largest;
  cv::Mat quantized(image.size(), CV_MAKETYPE(CV_32S, image.channels()));
  for (int y = 0; y < image.rows; ++y) {
    const float* row = image.ptr<float>(y);
    int* out = quantized.ptr<int>(y);
    for (int i = 0; i < n; ++i) {
      out[i] = std::isfinite(row[i]) ? static_cast<int>(std::lround(row[i] * scale)) : 0;
    }
  }
  accumulate_integer<int>(quantized, mass, mx, my);
}

}  // namespace

Moments image_moments(const cv::Mat& image) {
  Wide mass = 0;
  Wide mx = 0;
  Wide my = 0;
  switch (image.depth()) {
    case CV_8U:  // sums of at most 2^24 samples of 255 fit 32 bits
      if (image.rows < (1 << 24) &&
          static_cast<long long>(image.cols) * image.channels() < (1 << 24))
        accumulate_columns<unsigned char, std::uint32_t>(image, mass, mx, my);
      else
        accumulate_columns<unsigned char, std::uint64_t>(image, mass, mx, my);
      break;
    case CV_16U:
      accumulate_columns<unsigned short, std::uint64_t>(image, mass, mx, my);
      break;
    case CV_32F:
      accumulate_float(image, mass, mx, my);
      break;
    default:
      throw Error("the moments scorer takes 8-bit, 16-bit or float images");
  }
  Moments m;
  m.first = {static_cast<double>(mx), static_cast<double>(my)};
  m.mass = static_cast<double>(mass);
  return m;
}

Eigen::Vector2d moments_direction(const Group& group) {
  // "Up" is (0, -1) with y down; turning it CCW by t gives (-sin t, -cos t).
  const double t = group.dihedral() ? std::numbers::pi / (2.0 * group.rotations()) : 0.0;
  return {-std::sin(t), -std::cos(t)};
}

std::vector<double> MomentsScorer::score(const Orbit& orbit) {
  const Eigen::Vector2d u = moments_direction(orbit.group());
  const Moments base = image_moments(orbit.canvas_image());
  // d(p) is doubled: u . m / (2 M S) is the centroid's offset along u in canvas widths.
  const double scale = 2.0 * base.mass * orbit.canvas().size.width;
  const cv::Size canvas = orbit.canvas().size;
  std::vector<double> scores(static_cast<std::size_t>(orbit.size()));
  for (int i = 0; i < orbit.size(); ++i) {
    double score = 0.0;
    // Turning the moment is right only when the element permutes the canvas's pixels: a quarter
    // turn of a non-square (keep) canvas is exact but crops and fills, so it is measured.
    const bool permutes = orbit.geometry(i).exact && (canvas.width == canvas.height ||
                                                      orbit.group().quarter_turns(i) % 2 == 0);
    if (permutes) {
      if (scale > 0)
        score = u.dot(orbit.group().linear(i) * base.first) / scale;
    } else {
      const Moments m = image_moments(orbit.element(i));
      const double s = 2.0 * m.mass * orbit.canvas().size.width;
      if (s > 0)
        score = u.dot(m.first) / s;
    }
    scores[static_cast<std::size_t>(i)] = score;
  }
  return scores;
}

}  // namespace eq
