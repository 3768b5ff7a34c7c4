#include "eq/action/map_field.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"
#include "eq/orbit.hpp"

namespace eq::action {
namespace {

enum class Layout { automatic, hw, hwc, chw };

std::string size_text(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// Nested numbers as one CV_64F plane per channel.
struct Planes {
  std::vector<cv::Mat> channels;
  Layout layout = Layout::hw;
};

double number_at(const Json& v, const std::string& where) {
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw Error(where + " must hold finite numbers, not " + show(v));
  }
  return v.get<double>();
}

Planes read_planes(const Json& value, Layout layout, const std::string& where) {
  const std::string shape = "nested arrays of numbers, rows of columns (of channels)";
  if (!value.is_array() || value.empty() || !value[0].is_array() || value[0].empty()) {
    throw Error(where + " must be a path or " + shape + ", not " + show(value));
  }
  const bool deep = value[0][0].is_array();
  if (layout == Layout::automatic) {
    layout = deep ? Layout::hwc : Layout::hw;
  }
  if ((layout == Layout::hw) == deep) {
    throw Error(where + " must be " + (deep ? "2" : "3") + " levels deep for layout " +
                (layout == Layout::hw    ? "hw"
                 : layout == Layout::hwc ? "hwc"
                                         : "chw"));
  }
  Planes out;
  out.layout = layout;
  const std::size_t a = value.size();
  const std::size_t b = value[0].size();
  const std::size_t c = deep ? value[0][0].size() : 1;
  const std::size_t rows = layout == Layout::chw ? b : a;
  const std::size_t cols = layout == Layout::chw ? c : b;
  const std::size_t channels = layout == Layout::chw ? a : c;
  for (std::size_t k = 0; k < channels; ++k) {
    out.channels.emplace_back(static_cast<int>(rows), static_cast<int>(cols), CV_64F);
  }
  for (std::size_t i = 0; i < a; ++i) {
    if (!value[i].is_array() || value[i].size() != b) {
      throw Error(where + " is not rectangular: element " + std::to_string(i) + " is " +
                  show(value[i]));
    }
    for (std::size_t j = 0; j < b; ++j) {
      const Json& cell = value[i][j];
      if (deep && (!cell.is_array() || cell.size() != c)) {
        throw Error(where + " is not rectangular at [" + std::to_string(i) + "][" +
                    std::to_string(j) + "]: " + show(cell));
      }
      for (std::size_t k = 0; k < c; ++k) {
        const double v = number_at(deep ? cell[k] : cell, where);
        if (layout == Layout::chw) {
          out.channels[i].at<double>(static_cast<int>(j), static_cast<int>(k)) = v;
        } else {
          out.channels[k].at<double>(static_cast<int>(i), static_cast<int>(j)) = v;
        }
      }
    }
  }
  return out;
}

Json write_planes(const Planes& planes) {
  Json out = Json::array();
  const int rows = planes.channels[0].rows;
  const int cols = planes.channels[0].cols;
  if (planes.layout == Layout::chw) {
    for (const auto& plane : planes.channels) {
      Json p = Json::array();
      for (int r = 0; r < rows; ++r) {
        Json row = Json::array();
        for (int c = 0; c < cols; ++c) {
          row.push_back(float_json(plane.at<double>(r, c)));
        }
        p.push_back(row);
      }
      out.push_back(p);
    }
    return out;
  }
  for (int r = 0; r < rows; ++r) {
    Json row = Json::array();
    for (int c = 0; c < cols; ++c) {
      if (planes.layout == Layout::hw) {
        row.push_back(float_json(planes.channels[0].at<double>(r, c)));
      } else {
        Json cell = Json::array();
        for (const auto& plane : planes.channels) {
          cell.push_back(float_json(plane.at<double>(r, c)));
        }
        row.push_back(cell);
      }
    }
    out.push_back(row);
  }
  return out;
}

// The map in the image file `path` (relative to `root` when that is given), one CV_64F plane
// per channel, laid out hw for one channel and hwc for more.
Planes file_planes(const std::string& path, const std::string& root, const std::string& where) {
  const std::filesystem::path file(path);
  const std::string resolved =
      root.empty() || file.is_absolute() ? path : (std::filesystem::path(root) / file).string();
  io::Frame frame;
  try {
    frame = io::read_image_file(resolved);
  } catch (const Error& e) {
    throw Error(where + " (" + quote(path) + "): " + e.what());
  }
  Planes planes;
  planes.layout = frame.image.channels() == 1 ? Layout::hw : Layout::hwc;
  std::vector<cv::Mat> channels;
  cv::split(frame.image, channels);
  for (const cv::Mat& channel : channels) {
    cv::Mat plane;
    channel.convertTo(plane, CV_64F);
    planes.channels.push_back(plane);
  }
  return planes;
}

// The largest amount by which `found` leaves the range of `expected` over each pixel's
// (2 slack + 1)^2 neighbourhood (with slack 0: the largest |found - expected|), over the pixels
// `coverage` marks (all when it is empty), neighbours included only when marked. One-sided:
// the map distance takes it both ways.
double map_difference(const cv::Mat& found, const cv::Mat& expected, int slack,
                      const cv::Mat& coverage) {
  const auto covered = [&](int y, int x) { return coverage.empty() || coverage.at<uchar>(y, x); };
  double worst = 0.0;
  for (int y = 0; y < expected.rows; ++y) {
    for (int x = 0; x < expected.cols; ++x) {
      if (!covered(y, x))
        continue;
      double low = expected.at<double>(y, x);
      double high = low;
      for (int dy = -slack; dy <= slack; ++dy) {
        for (int dx = -slack; dx <= slack; ++dx) {
          const int ny = y + dy;
          const int nx = x + dx;
          if (ny < 0 || nx < 0 || ny >= expected.rows || nx >= expected.cols || !covered(ny, nx))
            continue;
          low = std::min(low, expected.at<double>(ny, nx));
          high = std::max(high, expected.at<double>(ny, nx));
        }
      }
      const double v = found.at<double>(y, x);
      worst = std::max(worst, std::max(low - v, v - high));
    }
  }
  return worst;
}

// One double plane through `map` onto `size`: an exact copy for grid permutations.
cv::Mat warp_plane(const cv::Mat& plane, const Affine2& map, cv::Size size,
                   Interpolation interpolation, double fill) {
  if (is_grid_permutation(map)) {
    const Affine2 back = map.inverse();
    cv::Mat out(size, CV_64F, cv::Scalar(fill));
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        const Eigen::Vector2d s = back.apply(Eigen::Vector2d(x, y));
        const long sx = std::lround(s.x());
        const long sy = std::lround(s.y());
        if (sx >= 0 && sy >= 0 && sx < plane.cols && sy < plane.rows) {
          out.at<double>(y, x) = plane.at<double>(static_cast<int>(sy), static_cast<int>(sx));
        }
      }
    }
    return out;
  }
  cv::Mat single;
  plane.convertTo(single, CV_32F);
  cv::Mat turned = warp_image(single, map, size, interpolation, fill);
  cv::Mat out;
  turned.convertTo(out, CV_64F);
  return out;
}

class MapType : public FieldType {
 public:
  MapType(Interpolation interpolation, double fill, Layout layout)
      : m_interpolation(interpolation), m_fill(fill), m_layout(layout) {}

  int components() const override { return 0; }
  Unit unit() const override { return Unit::map; }

  Json apply(const Json& value, const FrameMap& map, const std::string& where) const override {
    if (!map.destination_size || !map.source_size) {
      throw Error(where + ": a map needs the sizes of both frames (a transform record)");
    }
    if (value.is_string() && map.map_files)
      return apply_file(value.get<std::string>(), map, where);
    Planes planes = value.is_string() ? file_planes(value.get<std::string>(), map.map_root, where)
                                      : read_planes(value, m_layout, where);
    if (value.is_string() && m_layout != Layout::automatic) {
      // Inline, the map is laid out as the field says (measure() reads it back so).
      if (m_layout == Layout::hw && planes.channels.size() != 1) {
        throw Error(where + " (" + quote(value.get<std::string>()) + ") has " +
                    std::to_string(planes.channels.size()) +
                    " channels, but the field's layout hw has one");
      }
      planes.layout = m_layout;
    }
    check_size(planes.channels[0].size(), *map.source_size, where);
    for (auto& plane : planes.channels) {
      plane = warp_plane(plane, map.pixels, *map.destination_size, m_interpolation, m_fill);
    }
    return write_planes(planes);
  }

  double distance(const Json& a, const Json& b, const std::string& where) const override {
    if (a.is_string() || b.is_string()) {
      return a == b ? 0.0 : 1.0;
    }
    const Planes pa = read_planes(a, m_layout, where);
    const Planes pb = read_planes(b, m_layout, where);
    if (pa.channels.size() != pb.channels.size() ||
        pa.channels[0].size() != pb.channels[0].size()) {
      throw Error(where + ": the two maps differ in shape");
    }
    double worst = 0.0;
    for (std::size_t k = 0; k < pa.channels.size(); ++k) {
      worst = std::max(worst, cv::norm(pa.channels[k], pb.channels[k], cv::NORM_INF));
    }
    return worst;
  }

  // unit.hpp's map distance of `a` (found) from `b` (expected).
  std::vector<Measure> measure(const Json& a, const Json& b, const std::string& where,
                               const Comparison& how) const override {
    // A map file is read (eq-check compares the maps, not their paths).
    const auto planes = [&](const Json& v) {
      return v.is_string() ? file_planes(v.get<std::string>(), how.map_root, where)
                           : read_planes(v, m_layout, where);
    };
    const Planes found = planes(a);
    const Planes expected = planes(b);
    if (found.channels.size() != expected.channels.size() ||
        found.channels[0].size() != expected.channels[0].size()) {
      throw Error(where + ": the two maps differ in shape");
    }
    cv::Mat coverage;
    if (how.coverage && how.coverage->size() == expected.channels[0].size())
      coverage = *how.coverage;
    double low = 0.0;
    double high = 0.0;
    bool seen = false;
    double worst = 0.0;
    for (std::size_t k = 0; k < found.channels.size(); ++k) {
      double plane_low = 0.0;
      double plane_high = 0.0;
      if (!coverage.empty() && cv::countNonZero(coverage) == 0)
        break;  // nothing to compare
      if (coverage.empty()) {
        cv::minMaxLoc(expected.channels[k], &plane_low, &plane_high);
      } else {
        cv::minMaxLoc(expected.channels[k], &plane_low, &plane_high, nullptr, nullptr, coverage);
      }
      low = seen ? std::min(low, plane_low) : plane_low;
      high = seen ? std::max(high, plane_high) : plane_high;
      seen = true;
      // Both ways: a found value outside the expected neighbourhood (a peak in the wrong
      // place), and an expected value outside the found one (a peak that vanished).
      const int slack = how.exact ? 0 : 1;
      worst =
          std::max({worst, map_difference(found.channels[k], expected.channels[k], slack, coverage),
                    map_difference(expected.channels[k], found.channels[k], slack, coverage)});
    }
    const double range = high > low ? high - low : 1.0;
    return {{"", Unit::map, worst / range}};
  }

  void describe(Json& field) const override {
    field["interpolation"] = to_string(m_interpolation);
    field["fill"] = m_fill;
    field["layout"] = m_layout == Layout::automatic ? "auto"
                      : m_layout == Layout::hw      ? "hw"
                      : m_layout == Layout::hwc     ? "hwc"
                                                    : "chw";
  }

 private:
  static void check_size(cv::Size got, cv::Size frame, const std::string& where) {
    if (got != frame) {
      throw Error(where + " is a " + size_text(got) + " map, but the frame it is in is " +
                  size_text(frame) + " (width x height)");
    }
  }

  Json apply_file(const std::string& path, const FrameMap& map, const std::string& where) const {
    namespace fs = std::filesystem;
    io::Frame frame = io::read_image_file(path);
    check_size(frame.image.size(), *map.source_size, where + " (" + quote(path) + ")");
    const cv::Mat turned =
        warp_image(frame.image, map.pixels, *map.destination_size, m_interpolation, m_fill);
    const fs::path in(path);
    fs::path out;
    if (!map.map_folder.empty()) {
      out = fs::path(map.map_folder) / in.filename();
    } else {
      out = in.parent_path() / (in.stem().string() + ".mapped" + in.extension().string());
    }
    std::error_code ec;
    if (fs::equivalent(in, out, ec)) {
      throw Error(where + ": the turned map would replace its input " + quote(path) +
                  "; give another --map-dir");
    }
    io::WriteOptions options;
    options.format = frame.format == io::Format::other
                         ? (turned.depth() == CV_32F ? io::Format::pfm : io::Format::png)
                         : frame.format;
    io::write_image_file(out.string(), turned, options);
    return Json(out.string());
  }

  Interpolation m_interpolation;
  double m_fill;
  Layout m_layout;
};

std::shared_ptr<const FieldType> parse_map_field(Attributes& attributes) {
  const Interpolation interpolation =
      parse_interpolation(attributes.choice("interpolation", {"bilinear", "nearest"}, "bilinear"));
  const double fill = attributes.number("fill").value_or(0.0);
  const std::string layout = attributes.choice("layout", {"auto", "hw", "hwc", "chw"}, "auto");
  return std::make_shared<MapType>(interpolation, fill,
                                   layout == "auto"  ? Layout::automatic
                                   : layout == "hw"  ? Layout::hw
                                   : layout == "hwc" ? Layout::hwc
                                                     : Layout::chw);
}

}  // namespace

cv::Mat map_coverage(const Affine2& source_to_destination, cv::Size source, cv::Size destination) {
  const Affine2 back = source_to_destination.inverse();
  constexpr double kSlack = 1e-9;
  cv::Mat coverage(destination, CV_8U, cv::Scalar(0));
  for (int y = 0; y < destination.height; ++y) {
    for (int x = 0; x < destination.width; ++x) {
      const Eigen::Vector2d s = back.apply(Eigen::Vector2d(x, y));
      coverage.at<uchar>(y, x) = s.x() >= -kSlack && s.y() >= -kSlack &&
                                         s.x() <= source.width - 1 + kSlack &&
                                         s.y() <= source.height - 1 + kSlack
                                     ? 255
                                     : 0;
    }
  }
  return coverage;
}

FieldTypeInfo map_type() {
  return {"map",
          "a heatmap or affordance map (an image path or nested arrays), turned like the "
          "observation; channels kept (interpolation=bilinear|nearest, fill=V, "
          "layout=hw|hwc|chw)",
          {"interpolation", "fill", "layout"},
          parse_map_field};
}

}  // namespace eq::action
