#pragma once
// Shared helpers of the unit tests: where the sources and the Debian test images are, test
// images of odd sizes and depths, and the independent oracles of the geometry.
//
// The oracles are written from conventions.md alone, in integer arithmetic, without calling the
// library's geometry (no Group::linear, no Affine2, no canvas code): a pixel p of a canvas of
// Sx x Sy pixels goes to p' with 2p' = (Sx-1, Sy-1) + R(t) F^m (2p - (Sx-1, Sy-1)), where
// R(90 deg) = [[0, 1], [-1, 0]] (CCW as displayed, y down) and F = diag(-1, 1).

#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eq/canon.hpp"
#include "eq/canvas.hpp"
#include "eq/group.hpp"
#include "eq/orbit.hpp"
#include "eq/record.hpp"

namespace eq::test {

std::string source_dir();
// The sample photographs of Debian's python3-skimage (astronaut.png, chelsea.png, ...).
std::string skimage_data_dir();
bool have_skimage();

// The message of the eq::Error that `f` throws, or "(no error)".
std::string error_of(const std::function<void()>& f);

// ---- test images ------------------------------------------------------------------------------

// A photograph of skimage's data folder read with cv::imread, 8-bit, converted to RGB (gray
// images stay one channel). Cached. Throws std::runtime_error when the file cannot be read.
const cv::Mat& photo(const std::string& name);
// The photographs the property tests use (those present on this machine).
std::vector<std::string> photo_names();
// The odd sizes every geometry test sweeps: 1x1 3x5 5x3 225x224 320x160 160x320 7x7 2x2.
std::vector<cv::Size> odd_sizes();
// The small ones of those (for sweeps over many groups and types).
std::vector<cv::Size> small_sizes();

// cv::resize with INTER_AREA (INTER_LINEAR when enlarging).
cv::Mat resized(const cv::Mat& image, cv::Size size);
// A crop of `size` around the image's centre (the image must be at least that large).
cv::Mat centre_crop(const cv::Mat& image, cv::Size size);
// A test image of `size` cut from photo `name` (resized to cover, then centre-cropped).
cv::Mat photo_sized(const std::string& name, cv::Size size);
// 8-bit -> 16-bit (x 257), 8-bit -> float (/ 255), and colour + height channel -> 4 channels.
cv::Mat to_u16(const cv::Mat& u8);
cv::Mat to_f32(const cv::Mat& u8);
cv::Mat with_height(const cv::Mat& rgb, const cv::Mat& height);
// Uniform random values of any depth and channel count (floats in [-1, 1]), reproducible.
cv::Mat random_image(cv::Size size, int type, unsigned seed);
// CV_16UC1 with the value y * W + x + 1 at (x, y): every pixel distinct (W * H < 65536).
cv::Mat label_image(cv::Size size);

// True when both images have the same type and size and the same bytes.
bool same_bytes(const cv::Mat& a, const cv::Mat& b);
// Mean absolute difference over all channels of the pixels where `mask` (8-bit) is nonzero.
double mean_abs_diff(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask);

// ---- oracles ----------------------------------------------------------------------------------

struct OracleCanvas {
  cv::Size size;
  cv::Point offset;
};
// The canvas from the conventions: square side max(W, H); diagonal side the smallest integer S
// with S^2 >= W^2 + H^2; keep W x H; offset floor((S - W) / 2), floor((S - H) / 2).
OracleCanvas oracle_canvas(cv::Size input, CanvasPolicy policy);

struct OracleElement {
  bool mirror = false;
  int rotation = 0;        // k of r^k
  int quarter_turns = -1;  // 0..3, or -1 when 2*pi*k/N is not a multiple of 90 degrees
};
// escnn's element order, from the group's kind and N only: i >= N is r^(i-N) f.
OracleElement oracle_decompose(bool dihedral, int rotations, int index);
OracleElement oracle_decompose(const Group& group, int index);

// Where canvas pixel p lands under F^mirror then `quarter_turns` CCW quarter turns about the
// canvas centre; nothing when it lands between pixels (keep policy, odd W - H, odd turns).
std::optional<cv::Point> oracle_map_point(cv::Size canvas, bool mirror, int quarter_turns,
                                          cv::Point p);
// The input placed on its canvas, pixel by pixel, the rest `fill`.
cv::Mat oracle_place(const cv::Mat& image, CanvasPolicy policy, double fill);
// A canvas image acted on pixel by pixel (pixels leaving the canvas are lost, pixels nobody
// lands on are `fill`); nothing when the action is not a grid permutation.
std::optional<cv::Mat> oracle_act(const cv::Mat& canvas_image, bool mirror, int quarter_turns,
                                  double fill);
// g_index . image on its canvas; nothing when the element is not exact there.
std::optional<cv::Mat> oracle_element(const cv::Mat& image, const Group& group, int index,
                                      CanvasPolicy policy, double fill);
// The same, failing the test (ADD_FAILURE) and returning an empty Mat when not exact.
cv::Mat oracle_exact(const cv::Mat& image, const Group& group, int index,
                     CanvasPolicy policy = CanvasPolicy::square, double fill = 0.0);
// 255 where a pixel of a W x H image lies inside the inscribed disk
// ((x-cx)^2 + (y-cy)^2 <= (min(W, H)/2)^2 with c = ((W-1)/2, (H-1)/2)), 0 outside.
cv::Mat oracle_disk(cv::Size size);
// `image` with every pixel outside the disk set to `fill`.
cv::Mat oracle_masked(const cv::Mat& image, double fill);

// ---- canonicalization with the built-in scorer ------------------------------------------------

OrbitSpec make_spec(const std::string& group, CanvasPolicy canvas = CanvasPolicy::square,
                    double fill = 0.0, bool disk_mask = false);

struct Canonical {
  TransformRecord record;
  cv::Mat image;  // the canonical image (a copy)
};
// canonicalize() with the moments scorer and kDefaultTieTolerance.
Canonical canon(const cv::Mat& image, const OrbitSpec& spec);

}  // namespace eq::test
