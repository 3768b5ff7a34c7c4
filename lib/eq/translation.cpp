#include "eq/translation.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"

namespace eq {
namespace {

// Sums of up to 2^28 pixels of weight 2^20 at coordinates up to 2^28 need more than 64 bits.
__extension__ typedef __int128 Wide;

// Weights are quantised to this many steps of the largest weight when they are not integers.
constexpr double kQuantisationSteps = 1 << 20;

// The exact sums that define the point: t = (x, y) / weight.
struct PixelSums {
  Wide weight = 0;
  Wide x = 0;
  Wide y = 0;
};

// w(p) of the header, in double: a per-pixel rule with a fixed order over the channels.
template <typename T>
double pixel_weight(const T* pixel, int channels, double background) {
  double w = 0.0;
  for (int c = 0; c < channels; ++c) {
    const double v = static_cast<double>(pixel[c]);
    if (!std::isfinite(v))
      return 0.0;
    w += std::abs(v - background);
  }
  return std::isfinite(w) ? w : 0.0;
}

template <typename T>
double largest_weight(const cv::Mat& image, double background) {
  double largest = 0.0;
  const int channels = image.channels();
  for (int y = 0; y < image.rows; ++y) {
    const T* row = image.ptr<T>(y);
    for (int x = 0; x < image.cols; ++x)
      largest = std::max(largest, pixel_weight(row + x * channels, channels, background));
  }
  return largest;
}

// Calls visit(x, y, w) with each pixel's integer weight (see the header's "Exactness").
template <typename T, typename Visit>
void visit_weights(const cv::Mat& image, double background, bool integral, double scale,
                   Visit&& visit) {
  const int channels = image.channels();
  for (int y = 0; y < image.rows; ++y) {
    const T* row = image.ptr<T>(y);
    for (int x = 0; x < image.cols; ++x) {
      const double w = pixel_weight(row + x * channels, channels, background);
      const std::int64_t q = integral ? static_cast<std::int64_t>(w) : std::llround(w * scale);
      visit(x, y, q);
    }
  }
}

// The sums of all three modes, in one pass.
struct AllPixelSums {
  PixelSums mass, foreground, peak;
  const PixelSums& of(Translation mode) const {
    return mode == Translation::mass ? mass : mode == Translation::foreground ? foreground : peak;
  }
};

void add(PixelSums& m, std::int64_t weight, int x, int y) {
  m.weight += weight;
  m.x += static_cast<Wide>(weight) * x;
  m.y += static_cast<Wide>(weight) * y;
}

template <typename T>
AllPixelSums moments_of(const cv::Mat& image, double background) {
  const bool integral = image.depth() != CV_32F && background == std::floor(background) &&
                        std::abs(background) <= 1e9;
  double scale = 1.0;
  if (!integral) {
    const double largest = largest_weight<T>(image, background);
    if (!(largest > 0.0))
      return {};
    scale = kQuantisationSteps / largest;
  }
  AllPixelSums m;
  std::int64_t best = 0;
  visit_weights<T>(image, background, integral, scale, [&](int x, int y, std::int64_t w) {
    if (w <= 0)
      return;
    add(m.mass, w, x, y);
    add(m.foreground, 1, x, y);
    if (w > best) {
      best = w;
      m.peak = {};
    }
    if (w == best)
      add(m.peak, 1, x, y);
  });
  return m;
}

AllPixelSums image_moments(const cv::Mat& image, double background) {
  if (image.empty())
    return {};
  switch (image.depth()) {
    case CV_8U:
      return moments_of<std::uint8_t>(image, background);
    case CV_16U:
      return moments_of<std::uint16_t>(image, background);
    case CV_32F:
      return moments_of<float>(image, background);
    default:
      throw Error("translation needs an 8-bit, 16-bit or float image, not OpenCV depth " +
                  std::to_string(image.depth()));
  }
}

Wide magnitude(Wide v) {
  return v < 0 ? -v : v;
}

// The sign of a - b for the fractions a = an / ad and b = bn / bd, ad and bd > 0. The products
// stay below 2^125 (sums of at most 2^76 times weights of at most 2^48).
int compare_fractions(Wide an, Wide ad, Wide bn, Wide bd) {
  const Wide left = an * bd;
  const Wide right = bn * ad;
  return left < right ? -1 : (left > right ? 1 : 0);
}

// The shift along one axis (see the header): round(c - t) with c = (side - 1) / 2 and
// t = offset + sum / weight; an exact half goes the way that brings the first tie-breaking point
// whose coordinate differs from t's nearer the centre, or away from zero when none differs.
int axis_shift(int side, int offset, Wide sum, Wide weight,
               const std::vector<std::pair<Wide, Wide>>& tie_breakers) {
  // c - t = numerator / (2 weight)
  const Wide numerator =
      (static_cast<Wide>(side - 1) - 2 * static_cast<Wide>(offset)) * weight - 2 * sum;
  const Wide denominator = 2 * weight;
  // floor and the remainder of numerator / denominator
  Wide floor_quotient = numerator / denominator;
  Wide remainder = numerator % denominator;
  if (remainder < 0) {
    remainder += denominator;
    floor_quotient -= 1;
  }
  Wide result = 0;
  if (2 * remainder < denominator) {
    result = floor_quotient;
  } else if (2 * remainder > denominator) {
    result = floor_quotient + 1;
  } else {
    // An exact half: the point may land half a pixel before or after the centre.
    int side_of_breaker = 0;  // the sign of u = t2 - t
    for (const auto& [other_sum, other_weight] : tie_breakers) {
      side_of_breaker = compare_fractions(other_sum, other_weight, sum, weight);
      if (side_of_breaker != 0)
        break;
    }
    if (side_of_breaker > 0)
      result = floor_quotient;  // t lands before the centre, t2 nearer it
    else if (side_of_breaker < 0)
      result = floor_quotient + 1;
    else
      result = numerator < 0 ? floor_quotient : floor_quotient + 1;  // half away from zero
  }
  if (magnitude(result) > std::numeric_limits<int>::max())
    throw Error("the centring shift does not fit in an int");
  return static_cast<int>(result);
}

}  // namespace

Translation parse_translation(const std::string& name) {
  if (name == "none")
    return Translation::none;
  if (name == "mass")
    return Translation::mass;
  if (name == "foreground")
    return Translation::foreground;
  if (name == "peak")
    return Translation::peak;
  throw UsageError("unknown translation " + quote(name) + did_you_mean(name, translation_names()) +
                   "; known: none, mass, foreground, peak");
}

std::string to_string(Translation translation) {
  switch (translation) {
    case Translation::mass:
      return "mass";
    case Translation::foreground:
      return "foreground";
    case Translation::peak:
      return "peak";
    case Translation::none:
      break;
  }
  return "none";
}

std::vector<std::string> translation_names() {
  return {"none", "mass", "foreground", "peak"};
}

std::optional<cv::Point2d> centring_point(const cv::Mat& image, Translation mode,
                                          double background) {
  if (mode == Translation::none)
    return std::nullopt;
  const PixelSums m = image_moments(image, background).of(mode);
  if (m.weight == 0)
    return std::nullopt;
  const auto w = static_cast<long double>(m.weight);
  return cv::Point2d(static_cast<double>(static_cast<long double>(m.x) / w),
                     static_cast<double>(static_cast<long double>(m.y) / w));
}

cv::Point centring_shift(const cv::Mat& image, const Canvas& canvas, Translation mode,
                         double background) {
  if (mode == Translation::none)
    return {0, 0};
  const AllPixelSums all = image_moments(image, background);
  const PixelSums& m = all.of(mode);
  if (m.weight == 0)
    return {0, 0};
  std::vector<std::pair<Wide, Wide>> x_breakers, y_breakers;
  for (Translation other : {Translation::mass, Translation::foreground, Translation::peak}) {
    if (other == mode)
      continue;
    x_breakers.emplace_back(all.of(other).x, all.of(other).weight);
    y_breakers.emplace_back(all.of(other).y, all.of(other).weight);
  }
  return {axis_shift(canvas.size.width, canvas.offset.x, m.x, m.weight, x_breakers),
          axis_shift(canvas.size.height, canvas.offset.y, m.y, m.weight, y_breakers)};
}

}  // namespace eq
