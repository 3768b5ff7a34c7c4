// Shared helpers of the unit tests (see test_support.hpp).
#include "test_support.hpp"

#include "eq/error.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "eq/score/moments.hpp"

namespace eq::test {

std::string source_dir() {
  return EQ_SOURCE_DIR;
}

std::string skimage_data_dir() {
  return "/usr/lib/python3/dist-packages/skimage/data";
}

bool have_skimage() {
  return std::filesystem::exists(skimage_data_dir() + "/astronaut.png");
}

const cv::Mat& photo(const std::string& name) {
  static std::map<std::string, cv::Mat> cache;
  auto it = cache.find(name);
  if (it != cache.end())
    return it->second;
  const std::string path = skimage_data_dir() + "/" + name;
  cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (image.empty())
    throw std::runtime_error("cannot read test image " + path);
  if (image.depth() != CV_8U) {
    cv::Mat u8;
    image.convertTo(u8, CV_8U, image.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
    image = u8;
  }
  cv::Mat rgb;
  if (image.channels() == 3) {
    cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, rgb, cv::COLOR_BGRA2RGB);
  } else {
    rgb = image;
  }
  return cache.emplace(name, rgb).first->second;
}

std::vector<std::string> photo_names() {
  std::vector<std::string> names;
  for (const char* name :
       {"astronaut.png", "chelsea.png", "coffee.png", "camera.png", "moon.png", "coins.png",
        "hubble_deep_field.jpg", "rocket.jpg", "retina.jpg", "motorcycle_left.png", "brick.png",
        "grass.png", "gravel.png", "page.png", "horse.png", "text.png"}) {
    if (std::filesystem::exists(skimage_data_dir() + "/" + name))
      names.emplace_back(name);
  }
  return names;
}

std::vector<cv::Size> odd_sizes() {
  return {{1, 1}, {3, 5}, {5, 3}, {225, 224}, {320, 160}, {160, 320}, {7, 7}, {2, 2}};
}

std::vector<cv::Size> small_sizes() {
  return {{1, 1}, {3, 5}, {5, 3}, {7, 7}, {2, 2}, {6, 4}, {9, 2}, {31, 24}};
}

cv::Mat resized(const cv::Mat& image, cv::Size size) {
  const bool shrink = size.width <= image.cols && size.height <= image.rows;
  cv::Mat out;
  cv::resize(image, out, size, 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

cv::Mat centre_crop(const cv::Mat& image, cv::Size size) {
  const cv::Point corner((image.cols - size.width) / 2, (image.rows - size.height) / 2);
  return image(cv::Rect(corner, size)).clone();
}

cv::Mat photo_sized(const std::string& name, cv::Size size) {
  const cv::Mat& source = photo(name);
  const double scale =
      std::max(double(size.width) / source.cols, double(size.height) / source.rows);
  const cv::Size cover(std::max(size.width, int(std::ceil(source.cols * scale))),
                       std::max(size.height, int(std::ceil(source.rows * scale))));
  return centre_crop(resized(source, cover), size);
}

cv::Mat to_u16(const cv::Mat& u8) {
  cv::Mat out;
  u8.convertTo(out, CV_16U, 257.0);
  return out;
}

cv::Mat to_f32(const cv::Mat& u8) {
  cv::Mat out;
  u8.convertTo(out, CV_32F, 1.0 / 255.0);
  return out;
}

cv::Mat with_height(const cv::Mat& rgb, const cv::Mat& height) {
  std::vector<cv::Mat> planes;
  cv::split(rgb, planes);
  cv::Mat h = height;
  if (h.channels() > 1)
    cv::cvtColor(height, h, cv::COLOR_RGB2GRAY);
  if (h.size() != rgb.size())
    h = resized(h, rgb.size());
  if (h.depth() != rgb.depth()) {
    cv::Mat converted;
    const double scale = rgb.depth() == CV_16U ? 257.0 : rgb.depth() == CV_32F ? 1.0 / 255.0 : 1.0;
    h.convertTo(converted, rgb.depth(), scale);
    h = converted;
  }
  while (planes.size() < 3)
    planes.push_back(planes.front());
  planes.push_back(h);
  cv::Mat out;
  cv::merge(planes, out);
  return out;
}

cv::Mat random_image(cv::Size size, int type, unsigned seed) {
  cv::Mat out(size, type);
  cv::RNG rng(seed);
  switch (CV_MAT_DEPTH(type)) {
    case CV_8U:
      rng.fill(out, cv::RNG::UNIFORM, 0, 256);
      break;
    case CV_16U:
      rng.fill(out, cv::RNG::UNIFORM, 0, 65536);
      break;
    default:
      rng.fill(out, cv::RNG::UNIFORM, -1.0, 1.0);
      break;
  }
  return out;
}

cv::Mat label_image(cv::Size size) {
  cv::Mat out(size, CV_16UC1);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      out.at<unsigned short>(y, x) = static_cast<unsigned short>(y * size.width + x + 1);
    }
  }
  return out;
}

bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != b.type() || a.size() != b.size())
    return false;
  const std::size_t row_bytes = std::size_t(a.cols) * a.elemSize();
  for (int y = 0; y < a.rows; ++y) {
    if (std::memcmp(a.ptr(y), b.ptr(y), row_bytes) != 0)
      return false;
  }
  return true;
}

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  cv::Mat da;
  cv::Mat db;
  a.convertTo(da, CV_64F);
  b.convertTo(db, CV_64F);
  cv::Mat diff;
  cv::absdiff(da, db, diff);
  const cv::Scalar m = cv::mean(diff, mask);
  double sum = 0.0;
  for (int c = 0; c < a.channels(); ++c)
    sum += m[c];
  return sum / a.channels();
}

OracleCanvas oracle_canvas(cv::Size input, CanvasPolicy policy) {
  cv::Size size = input;
  if (policy == CanvasPolicy::square) {
    const int side = input.width > input.height ? input.width : input.height;
    size = {side, side};
  } else if (policy == CanvasPolicy::diagonal) {
    const long long d2 = 1LL * input.width * input.width + 1LL * input.height * input.height;
    long long side = 1;
    while (side * side < d2)
      ++side;
    size = {int(side), int(side)};
  }
  return {size, {(size.width - input.width) / 2, (size.height - input.height) / 2}};
}

OracleElement oracle_decompose(bool dihedral, int rotations, int index) {
  OracleElement e;
  e.mirror = dihedral && index >= rotations;
  e.rotation = e.mirror ? index - rotations : index;
  e.quarter_turns = (4 * e.rotation) % rotations == 0 ? 4 * e.rotation / rotations : -1;
  return e;
}

OracleElement oracle_decompose(const Group& group, int index) {
  return oracle_decompose(group.dihedral(), group.rotations(), index);
}

std::optional<cv::Point> oracle_map_point(cv::Size canvas, bool mirror, int quarter_turns,
                                          cv::Point p) {
  // Doubled offsets from the centre ((W-1)/2, (H-1)/2) are integers.
  long long dx = 2LL * p.x - (canvas.width - 1);
  long long dy = 2LL * p.y - (canvas.height - 1);
  if (mirror)
    dx = -dx;  // F = diag(-1, 1) first
  for (int q = 0; q < quarter_turns; ++q) {
    // R(90 deg) = [[cos, sin], [-sin, cos]] = [[0, 1], [-1, 0]]: x' = y, y' = -x.
    const long long x = dy;
    const long long y = -dx;
    dx = x;
    dy = y;
  }
  const long long x2 = dx + (canvas.width - 1);
  const long long y2 = dy + (canvas.height - 1);
  if (x2 % 2 != 0 || y2 % 2 != 0)
    return std::nullopt;
  return cv::Point(int(x2 / 2), int(y2 / 2));
}

cv::Mat oracle_place(const cv::Mat& image, CanvasPolicy policy, double fill) {
  const OracleCanvas canvas = oracle_canvas(image.size(), policy);
  cv::Mat out(canvas.size, image.type(), cv::Scalar::all(fill));
  const std::size_t bytes = image.elemSize();
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      std::memcpy(out.ptr(y + canvas.offset.y, x + canvas.offset.x), image.ptr(y, x), bytes);
    }
  }
  return out;
}

std::optional<cv::Mat> oracle_act(const cv::Mat& canvas_image, bool mirror, int quarter_turns,
                                  double fill) {
  if (quarter_turns < 0)
    return std::nullopt;
  cv::Mat out(canvas_image.size(), canvas_image.type(), cv::Scalar::all(fill));
  const std::size_t bytes = canvas_image.elemSize();
  for (int y = 0; y < canvas_image.rows; ++y) {
    for (int x = 0; x < canvas_image.cols; ++x) {
      const auto q = oracle_map_point(canvas_image.size(), mirror, quarter_turns, {x, y});
      if (!q)
        return std::nullopt;
      if (q->x < 0 || q->y < 0 || q->x >= out.cols || q->y >= out.rows)
        continue;
      std::memcpy(out.ptr(q->y, q->x), canvas_image.ptr(y, x), bytes);
    }
  }
  return out;
}

std::optional<cv::Mat> oracle_element(const cv::Mat& image, const Group& group, int index,
                                      CanvasPolicy policy, double fill) {
  const OracleElement e = oracle_decompose(group, index);
  return oracle_act(oracle_place(image, policy, fill), e.mirror, e.quarter_turns, fill);
}

cv::Mat oracle_exact(const cv::Mat& image, const Group& group, int index, CanvasPolicy policy,
                     double fill) {
  auto out = oracle_element(image, group, index, policy, fill);
  if (!out) {
    ADD_FAILURE() << "element " << index << " of " << group.name() << " is not exact on "
                  << image.cols << "x" << image.rows;
    return {};
  }
  return *out;
}

cv::Mat oracle_disk(cv::Size size) {
  cv::Mat inside(size, CV_8U, cv::Scalar(0));
  // Doubled coordinates: (2x - (W-1))^2 + (2y - (H-1))^2 <= min(W, H)^2.
  const long long r2 = 1LL * std::min(size.width, size.height) * std::min(size.width, size.height);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const long long dx = 2LL * x - (size.width - 1);
      const long long dy = 2LL * y - (size.height - 1);
      inside.at<unsigned char>(y, x) = dx * dx + dy * dy <= r2 ? 255 : 0;
    }
  }
  return inside;
}

cv::Mat oracle_masked(const cv::Mat& image, double fill) {
  cv::Mat out = image.clone();
  const cv::Mat inside = oracle_disk(image.size());
  const cv::Mat fill_pixel(1, 1, image.type(), cv::Scalar::all(fill));
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      if (!inside.at<unsigned char>(y, x))
        std::memcpy(out.ptr(y, x), fill_pixel.ptr(), image.elemSize());
    }
  }
  return out;
}

OrbitSpec make_spec(const std::string& group, CanvasPolicy canvas, double fill, bool disk_mask) {
  OrbitSpec spec;
  spec.group = Group::parse(group);
  spec.canvas = canvas;
  spec.fill = fill;
  spec.disk_mask = disk_mask;
  return spec;
}

Canonical canon(const cv::Mat& image, const OrbitSpec& spec) {
  const Orbit orbit(image, spec);
  MomentsScorer scorer;
  const std::vector<double> scores = scorer.score(orbit);
  Canonical out;
  out.record = canonicalize(orbit, scores, scorer.name(), kDefaultTieTolerance);
  out.image = orbit.element(out.record.element).clone();
  return out;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace eq::test
