// The properties of conventions section 4 on real photographs, with g . I made by the oracle
// (never by the library): invariance canon(g.I) == canon(I) byte for byte and consistency
// g_est(g.I) == g * g_est(I) for the exact groups, on 8-bit, 16-bit, float and 4-channel
// images, square and not; and measured tolerances for the approximate group C8. The exact
// groups are also tested on generated images, which need no optional package (the photographs
// are python3-skimage's; without it those tests are skipped, the generated ones still run).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <opencv2/imgproc.hpp>

#include "eq/canon.hpp"
#include "eq/score/moments.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

struct TestImage {
  std::string name;
  cv::Mat image;
};

// A source of test images: its name, and its 8-bit image at any size.
struct ImageSource {
  std::string name;
  std::function<cv::Mat(cv::Size)> at;
};

std::vector<ImageSource> photo_sources() {
  std::vector<ImageSource> out;
  for (const std::string& name : test::photo_names())
    out.push_back({name, [name](cv::Size size) { return test::photo_sized(name, size); }});
  return out;
}

// A seeded 8-bit BGR image of `size` that needs no file: per channel a gradient of its own
// direction, four Gaussian blobs of seeded centre, radius and brightness, and noise of
// standard deviation 6 levels. Like a photograph it has no symmetry, so the moments scorer's
// choices are clear; unlike a resized photograph it has detail at every size, 1x1 included.
cv::Mat generated_image(cv::Size size, std::uint64_t seed) {
  cv::RNG rng(seed);
  const double w = size.width;
  const double h = size.height;
  double gradient[3][2];
  double blob[4][6];  // centre x, centre y (fractions), radius (fraction of the side), 3 levels
  for (auto& g : gradient) {
    g[0] = rng.uniform(-60.0, 60.0);
    g[1] = rng.uniform(-60.0, 60.0);
  }
  for (auto& b : blob) {
    b[0] = rng.uniform(0.0, 1.0);
    b[1] = rng.uniform(0.0, 1.0);
    b[2] = rng.uniform(0.08, 0.35);
    for (int c = 0; c < 3; ++c)
      b[3 + c] = rng.uniform(-90.0, 110.0);
  }
  cv::Mat out(size, CV_8UC3);
  const double side = std::max(w, h);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const double u = (x + 0.5) / w;
      const double v = (y + 0.5) / h;
      for (int c = 0; c < 3; ++c) {
        double level = 120 + gradient[c][0] * (u - 0.5) + gradient[c][1] * (v - 0.5);
        for (const auto& b : blob) {
          const double dx = (u - b[0]) * w / side;
          const double dy = (v - b[1]) * h / side;
          level += b[3 + c] * std::exp(-(dx * dx + dy * dy) / (2 * b[2] * b[2]));
        }
        level += rng.gaussian(6.0);
        out.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<unsigned char>(level);
      }
    }
  }
  return out;
}

std::vector<ImageSource> generated_sources() {
  std::vector<ImageSource> out;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    out.push_back({"generated-" + std::to_string(seed),
                   [seed](cv::Size size) { return generated_image(size, seed); }});
  }
  return out;
}

// Every image of `sources` at a few sizes (square and not, odd and even), in every depth.
std::vector<TestImage> property_images(const std::vector<ImageSource>& sources) {
  std::vector<TestImage> out;
  const cv::Size sizes[] = {{33, 33}, {24, 24}, {41, 29}, {29, 40}};
  for (std::size_t p = 0; p < sources.size(); ++p) {
    for (cv::Size size : sizes) {
      const cv::Mat u8 = sources[p].at(size);
      const cv::Mat height = sources[(p + 1) % sources.size()].at(size);
      const std::string base =
          sources[p].name + " " + std::to_string(size.width) + "x" + std::to_string(size.height);
      out.push_back({base + " u8", u8});
      out.push_back({base + " u16", test::to_u16(u8)});
      out.push_back({base + " f32", test::to_f32(u8)});
      out.push_back({base + " u8+height", test::with_height(u8, height)});
      out.push_back({base + " f32+height", test::with_height(test::to_f32(u8), height)});
    }
  }
  // The sizes of the geometry sweeps, once each.
  const std::string first = sources.empty() ? "" : sources.front().name;
  for (cv::Size size : test::odd_sizes()) {
    if (first.empty())
      break;
    const cv::Mat u8 = sources.front().at(size);
    out.push_back(
        {first + " " + std::to_string(size.width) + "x" + std::to_string(size.height), u8});
    out.push_back({first + " f32 " + std::to_string(size.width) + "x" + std::to_string(size.height),
                   test::to_f32(u8)});
  }
  return out;
}

struct Tally {
  int checked = 0;
  int ambiguous = 0;
};

// Invariance and consistency of one image under every element of an exact group.
void check_exact_properties(const TestImage& t, const OrbitSpec& spec, Tally& tally) {
  SCOPED_TRACE(t.name + " " + spec.group.name() + (spec.disk_mask ? " disk" : "") + " fill " +
               std::to_string(spec.fill));
  const Group& g = spec.group;
  const test::Canonical c = test::canon(t.image, spec);
  // I = g_est . I_c: the input's canvas is the canonical image acted on by g_est.
  cv::Mat canvas = test::oracle_place(t.image, CanvasPolicy::square, spec.fill);
  if (spec.disk_mask)
    canvas = test::oracle_masked(canvas, spec.fill);
  EXPECT_TRUE(test::same_bytes(
      test::oracle_exact(c.image, g, c.record.g_est(), CanvasPolicy::square, spec.fill), canvas));
  ++tally.checked;
  if (c.record.ambiguous)
    ++tally.ambiguous;
  for (int e = 0; e < g.order(); ++e) {
    // g . I: for a non-square input, the element image on the square canvas.
    const cv::Mat turned = test::oracle_exact(t.image, g, e, CanvasPolicy::square, spec.fill);
    const test::Canonical ct = test::canon(turned, spec);
    EXPECT_TRUE(test::same_bytes(ct.image, c.image)) << "invariance fails for g = " << e;
    EXPECT_EQ(ct.record.ambiguous, c.record.ambiguous) << "g = " << e;
    if (!c.record.ambiguous && !ct.record.ambiguous) {
      EXPECT_EQ(ct.record.g_est(), g.compose(e, c.record.g_est()))
          << "consistency fails for g = " << e;
    }
  }
}

void expect_exact_groups_hold(const std::vector<TestImage>& images) {
  ASSERT_FALSE(images.empty());
  for (const char* group : {"C1", "C2", "C4", "D1", "D2", "D4"}) {
    Tally tally;
    for (const TestImage& t : images)
      check_exact_properties(t, test::make_spec(group), tally);
    // The images are not symmetric: consistency is checked on nearly all of them.
    std::printf("[ measured ] %s: %d images, %d ambiguous\n", group, tally.checked,
                tally.ambiguous);
    if (std::string(group) != "C1") {
      EXPECT_LE(tally.ambiguous * 50, tally.checked) << group;
    }
  }
}

void expect_fill_and_disk_mask_hold(const std::vector<TestImage>& images) {
  ASSERT_FALSE(images.empty());
  for (const char* group : {"C4", "D4"}) {
    Tally tally;
    for (std::size_t k = 0; k < images.size(); k += 3) {
      check_exact_properties(images[k], test::make_spec(group, CanvasPolicy::square, 255.0), tally);
      check_exact_properties(images[k], test::make_spec(group, CanvasPolicy::square, 0.0, true),
                             tally);
    }
    EXPECT_LE(tally.ambiguous * 50, tally.checked) << group;
  }
}

TEST(Properties, ExactGroupsOnPhotographs) {
  if (!test::have_skimage())
    GTEST_SKIP() << "python3-skimage's photographs are not installed";
  expect_exact_groups_hold(property_images(photo_sources()));
}

TEST(Properties, ExactGroupsOnGeneratedImages) {
  expect_exact_groups_hold(property_images(generated_sources()));
}

// A fill value, and the disk mask, on the exact groups.
TEST(Properties, ExactGroupsWithFillAndDiskMask) {
  if (!test::have_skimage())
    GTEST_SKIP() << "python3-skimage's photographs are not installed";
  expect_fill_and_disk_mask_hold(property_images(photo_sources()));
}

TEST(Properties, ExactGroupsWithFillAndDiskMaskOnGeneratedImages) {
  expect_fill_and_disk_mask_hold(property_images(generated_sources()));
}

// C8 is approximate: 45-degree elements interpolate. g . I for those is made by cv::warpAffine
// about the centre ((S-1)/2, (S-1)/2) with OpenCV's own rotation matrix (bilinear), on the disk
// masked square canvas; quarter turns by the exact oracle.
//
// Measured (Debian python3-skimage's 16 photographs at 65x65, 81x81 and 97x61, OpenCV 4.6;
// 48 images x 7 elements = 336 cases; margins in canvas widths):
//   consistency g_est(g.I) == g * g_est(I): 328/336 overall;
//     182/182 where I's margin > 0.002 (the largest margin of a failure is 0.00039);
//   mean abs error of canon(g.I) vs canon(I) inside the disk, 8-bit levels, consistent cases:
//     mean 1.63, worst 9.79;
//   quarter turns give byte-identical canonical images in 78/144 cases (when the canonical
//     element is itself a 45-degree one, warpAffine's rounding is not turn-equivariant).
// Asserted with slack: >= 95% consistent, all consistent above margin 0.002, mean MAE <= 2.5,
// worst MAE <= 14.
TEST(Properties, ApproximateGroupC8WithinMeasuredTolerance) {
  if (!test::have_skimage())
    GTEST_SKIP() << "python3-skimage's photographs are not installed";
  const OrbitSpec spec = test::make_spec("C8", CanvasPolicy::square, 0.0, true);
  const Group& g = spec.group;
  int cases = 0;
  int consistent = 0;
  int clear_cases = 0;
  int clear_consistent = 0;
  int identical_quarter = 0;
  int quarter = 0;
  double worst_failing_margin = 0;  // the largest margin of I among inconsistent cases
  double mae_sum = 0;
  double mae_worst = 0;
  int mae_count = 0;
  for (const std::string& name : test::photo_names()) {
    for (cv::Size size : {cv::Size(65, 65), cv::Size(81, 81), cv::Size(97, 61)}) {
      const cv::Mat image = test::photo_sized(name, size);
      const test::Canonical c = test::canon(image, spec);
      const cv::Mat canvas =
          test::oracle_masked(test::oracle_place(image, CanvasPolicy::square, 0), 0);
      const int side = canvas.cols;
      const double centre = (side - 1) / 2.0;
      // The inner disk (2 pixels in from the mask's edge): the interpolated border is excluded.
      cv::Mat inner(canvas.size(), CV_8U, cv::Scalar(0));
      cv::circle(inner, {int(centre), int(centre)}, side / 2 - 2, cv::Scalar(255), cv::FILLED);
      const double margin = c.record.margin.value_or(0.0);
      for (int e = 1; e < g.order(); ++e) {
        cv::Mat turned;
        if (e % 2 == 0) {
          turned = test::oracle_exact(canvas, g, e);
        } else {
          const cv::Mat m =
              cv::getRotationMatrix2D(cv::Point2f(float(centre), float(centre)), 45.0 * e, 1.0);
          cv::warpAffine(canvas, turned, m, canvas.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                         cv::Scalar::all(0));
        }
        const test::Canonical ct = test::canon(turned, spec);
        const bool ok = ct.record.g_est() == g.compose(e, c.record.g_est());
        ++cases;
        consistent += ok;
        if (!ok)
          worst_failing_margin = std::max(worst_failing_margin, margin);
        if (margin > 0.002) {
          ++clear_cases;
          clear_consistent += ok;
          EXPECT_TRUE(ok) << name << " " << size << " g = " << e << " margin " << margin;
        }
        if (e % 2 == 0) {
          ++quarter;
          identical_quarter += test::same_bytes(ct.image, c.image);
        }
        if (ok) {
          const double mae = test::mean_abs_diff(ct.image, c.image, inner);
          mae_sum += mae;
          mae_worst = std::max(mae_worst, mae);
          ++mae_count;
        }
      }
    }
  }
  ASSERT_GT(cases, 0);
  std::printf(
      "[ measured ] C8: consistent %d/%d (margin > 0.002: %d/%d; largest margin of a failure "
      "%.5f); quarter turns byte-identical %d/%d; MAE mean %.3f worst %.3f over %d\n",
      consistent, cases, clear_consistent, clear_cases, worst_failing_margin, identical_quarter,
      quarter, mae_sum / std::max(1, mae_count), mae_worst, mae_count);
  EXPECT_GE(consistent, 0.95 * cases);
  EXPECT_GE(clear_cases, cases / 3);  // the margin rule is not vacuous
  EXPECT_EQ(clear_consistent, clear_cases);
  EXPECT_LE(mae_sum / std::max(1, mae_count), 2.5);
  EXPECT_LE(mae_worst, 14.0);
}

}  // namespace
}  // namespace eq
