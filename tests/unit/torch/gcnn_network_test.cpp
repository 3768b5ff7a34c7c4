// The networks eq_torch_train builds (eq/plugin/torch/network.hpp), checked from outside: built
// through the plug-in's C interface with seeded random weights (0 epochs), saved, loaded back as
// any TorchScript model, and run on an image and on that image turned by a plain pixel loop
// (test_support's oracles). The group's products come from 2 x 2 matrices here, not from
// eq::Group or the plug-in.
//   exact     for C4 and D4 (free filters) and for the quarter turns and mirrors of C8 and D8
//             (steerable filters), every layer's fields (lifting, group convolutions, the
//             max pools at even and odd sizes) and the pooled activations move as the regular
//             representation says: out(g . I)[f, j] = g . out(I)[f, g^-1 j], within float
//             round-off (the sums run in another order)
//   off-grid  C8 and C16: the activations of a smooth image turned by 45 degrees (bilinear, by
//             a loop here) fit the relabeling of that element best, within a share of their
//             spread; a turn-symmetric image gives every element the same activation (the
//             steerable basis has no preferred turn)
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "eq/score/dnn_plugin.hpp"
#include "eq/score/torch_plugin.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

namespace fs = std::filesystem;

// The element's 2 x 2 action on pixel offsets (y down): R(t) F^m, R(t) = [[c, s], [-s, c]],
// F = diag(-1, 1); and the index of a product found by comparing matrices.
struct Matrix {
  double a, b, c, d;
};
Matrix element_matrix(bool dihedral, int n, int index) {
  const bool mirror = dihedral && index >= n;
  const double t = 2 * std::numbers::pi * (index % n) / n;
  const double co = std::cos(t), si = std::sin(t);
  const double f = mirror ? -1.0 : 1.0;
  return {co * f, si, -si * f, co};
}
int product(bool dihedral, int n, int x, int y) {
  const Matrix p = element_matrix(dihedral, n, x), q = element_matrix(dihedral, n, y);
  const Matrix r{p.a * q.a + p.b * q.c, p.a * q.b + p.b * q.d, p.c * q.a + p.d * q.c,
                 p.c * q.b + p.d * q.d};
  const int order = dihedral ? 2 * n : n;
  for (int k = 0; k < order; ++k) {
    const Matrix e = element_matrix(dihedral, n, k);
    if (std::abs(e.a - r.a) + std::abs(e.b - r.b) + std::abs(e.c - r.c) + std::abs(e.d - r.d) <
        1e-9) {
      return k;
    }
  }
  ADD_FAILURE() << "no product";
  return 0;
}
int inverse(bool dihedral, int n, int x) {
  const int order = dihedral ? 2 * n : n;
  for (int k = 0; k < order; ++k) {
    if (product(dihedral, n, x, k) == 0)
      return k;
  }
  ADD_FAILURE() << "no inverse";
  return 0;
}

class TempDir {
 public:
  TempDir() {
    char name[] = "/tmp/eq-gcnn-test-XXXXXX";
    m_path = ::mkdtemp(name);
  }
  ~TempDir() { fs::remove_all(m_path); }
  std::string file(const std::string& name) const { return m_path + "/" + name; }

 private:
  std::string m_path;
};

// A network of `spec` with its seeded initial weights (0 epochs), saved to `path`.
void build_network(const plugin::TorchTrainSpec& spec_in, const std::string& path) {
  plugin::TorchTrainSpec spec = spec_in;
  spec.epochs = 0;
  // eq_torch_train needs data; 0 epochs never reads past one image's floats.
  const int order = spec.dihedral ? 2 * spec.rotations : spec.rotations;
  const int per_image = spec.kind == plugin::kTorchReferenceNetwork ? order : 1;
  std::vector<float> inputs(
      static_cast<std::size_t>(per_image * spec.channels * spec.height * spec.width), 0.5f);
  plugin::TorchTrainData data;
  data.inputs = inputs.data();
  data.images = 1;
  data.per_image = per_image;
  plugin::TorchTrainResult result;
  plugin::DnnMessage message;
  plugin::TorchTrained* trained =
      torch_plugin().train(&spec, &data, nullptr, nullptr, &result, &message);
  ASSERT_NE(trained, nullptr) << message.text;
  std::ofstream(path, std::ios::binary)
      .write(result.model, static_cast<std::streamsize>(result.model_size));
  torch_plugin().trained_free(trained);
}

// The image (CV_32FC(C), S x S) as one NCHW batch item.
std::vector<float> planar(const cv::Mat& image) {
  std::vector<cv::Mat> planes;
  cv::split(image, planes);
  std::vector<float> out;
  for (const cv::Mat& p : planes)
    out.insert(out.end(), p.begin<float>(), p.end<float>());
  return out;
}

Tensor run(TorchNetwork& net, const cv::Mat& image) {
  return net.forward(planar(image).data(), {1, image.channels(), image.rows, image.cols});
}

// Channel `c` of a (1, C, H, W) tensor as a CV_32F plane.
cv::Mat channel(const Tensor& t, std::int64_t c) {
  const auto h = static_cast<int>(t.shape[2]), w = static_cast<int>(t.shape[3]);
  return cv::Mat(h, w, CV_32F, const_cast<float*>(t.data.data()) + c * h * w).clone();
}

// g . plane, exactly (mirror x first, then quarter turns), by the test's own pixel loop.
cv::Mat act(const cv::Mat& plane, const test::OracleElement& e) {
  const auto turned = test::oracle_act(plane, e.mirror, e.quarter_turns, 0.0);
  EXPECT_TRUE(turned.has_value());
  return turned.value_or(cv::Mat());
}

// A smooth test image: Gaussian blobs of different sizes and brightness off the centre.
cv::Mat smooth_image(int side, int channels) {
  cv::Mat image(side, side, CV_32FC(channels));
  const double c = (side - 1) / 2.0;
  for (int y = 0; y < side; ++y) {
    for (int x = 0; x < side; ++x) {
      for (int k = 0; k < channels; ++k) {
        const double b1 =
            std::exp(-(std::pow(x - c + 0.2 * side, 2) + std::pow(y - c + 0.15 * side, 2)) /
                     (2 * std::pow(0.12 * side, 2)));
        const double b2 =
            std::exp(-(std::pow(x - c - 0.18 * side, 2) + std::pow(y - c - 0.05 * side, 2)) /
                     (2 * std::pow(0.08 * side, 2)));
        image.ptr<float>(y)[x * channels + k] = static_cast<float>(b1 + (0.6 - 0.1 * k) * b2);
      }
    }
  }
  return image;
}

// `image` turned by `degrees` counter-clockwise as displayed about its centre, bilinear, 0
// outside: output pixel p samples the input at c + R(-t)(p - c).
cv::Mat turn_bilinear(const cv::Mat& image, double degrees) {
  const double t = degrees * std::numbers::pi / 180, co = std::cos(t), si = std::sin(t);
  const double cx = (image.cols - 1) / 2.0, cy = (image.rows - 1) / 2.0;
  const int channels = image.channels();
  cv::Mat out(image.size(), image.type(), cv::Scalar::all(0));
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      // The inverse turn, R(-t) = [[c, -s], [s, c]] in (x, y) with y down.
      const double sx = cx + co * (x - cx) - si * (y - cy);
      const double sy = cy + si * (x - cx) + co * (y - cy);
      const int x0 = static_cast<int>(std::floor(sx)), y0 = static_cast<int>(std::floor(sy));
      const double fx = sx - x0, fy = sy - y0;
      for (int k = 0; k < channels; ++k) {
        double v = 0;
        for (int dy = 0; dy < 2; ++dy) {
          for (int dx = 0; dx < 2; ++dx) {
            const int xx = x0 + dx, yy = y0 + dy;
            if (xx < 0 || yy < 0 || xx >= image.cols || yy >= image.rows)
              continue;
            v += (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * image.ptr<float>(yy)[xx * channels + k];
          }
        }
        out.ptr<float>(y)[x * channels + k] = static_cast<float>(v);
      }
    }
  }
  return out;
}

plugin::TorchTrainSpec group_spec(int rotations, bool dihedral, int channels, int side, int layers,
                                  bool pooled) {
  plugin::TorchTrainSpec spec;
  spec.kind = plugin::kTorchGroupNetwork;
  spec.rotations = rotations;
  spec.dihedral = dihedral ? 1 : 0;
  spec.channels = channels;
  spec.height = spec.width = side;
  spec.layers = layers;
  spec.kernel = 5;
  spec.width_per_layer = 2;
  spec.pooled = pooled ? 1 : 0;
  spec.seed = 7;
  return spec;
}

class GroupNetworkTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(torch_plugin().loaded()) << torch_plugin().problem; }
  TempDir dir;
};

// Every exact element of the group: out(g . I)[f, j] == g . out(I)[f, g^-1 j].
void expect_exactly_equivariant(int rotations, bool dihedral, int channels, int side, int layers,
                                bool pooled, const std::string& path) {
  SCOPED_TRACE((dihedral ? "D" : "C") + std::to_string(rotations) + " " + std::to_string(side) +
               "x" + std::to_string(side) + ", " + std::to_string(layers) + " layers" +
               (pooled ? ", pooled" : ""));
  build_network(group_spec(rotations, dihedral, channels, side, layers, pooled), path);
  TorchNetwork net(path, "cpu", 1);
  const cv::Mat image = test::random_image({side, side}, CV_32FC(channels), 11);
  const Tensor out = run(net, image);
  const int order = dihedral ? 2 * rotations : rotations;
  const std::int64_t fields = out.shape[1] / order;
  ASSERT_EQ(out.shape[1], fields * order);
  double scale = 0;
  for (const float v : out.data)
    scale = std::max(scale, double(std::abs(v)));
  ASSERT_GT(scale, 0);
  int checked = 0;
  for (int g = 1; g < order; ++g) {
    const test::OracleElement e = test::oracle_decompose(dihedral, rotations, g);
    if (e.quarter_turns < 0)
      continue;
    ++checked;
    const Tensor turned = run(net, act(image, e));
    ASSERT_EQ(turned.shape, out.shape);
    const int g_inverse = inverse(dihedral, rotations, g);
    double worst = 0;
    for (std::int64_t f = 0; f < fields; ++f) {
      for (int j = 0; j < order; ++j) {
        const std::int64_t from = f * order + product(dihedral, rotations, g_inverse, j);
        cv::Mat want;
        if (pooled) {
          want = cv::Mat(1, 1, CV_32F, cv::Scalar(out.data[static_cast<std::size_t>(from)]));
        } else {
          want = act(channel(out, from), e);
        }
        const cv::Mat got =
            pooled ? cv::Mat(1, 1, CV_32F,
                             cv::Scalar(turned.data[static_cast<std::size_t>(f * order + j)]))
                   : channel(turned, f * order + j);
        worst = std::max(worst, cv::norm(got, want, cv::NORM_INF));
      }
    }
    EXPECT_LE(worst, 1e-5 * scale) << "element " << g;
  }
  EXPECT_GE(checked, 1);
}

TEST_F(GroupNetworkTest, C4AndD4LayersAreExactlyEquivariantAtEvenAndOddSizes) {
  for (const bool dihedral : {false, true}) {
    for (const int side : {9, 12, 13}) {
      for (const int layers : {1, 2, 3}) {
        expect_exactly_equivariant(4, dihedral, side == 12 ? 3 : 1, side, layers, false,
                                   dir.file("net.pt"));
      }
    }
    expect_exactly_equivariant(4, dihedral, 3, 16, 3, true, dir.file("net.pt"));
  }
}

TEST_F(GroupNetworkTest, C8AndD8AreExactlyEquivariantUnderTheirQuarterTurnsAndMirrors) {
  expect_exactly_equivariant(8, false, 3, 12, 2, false, dir.file("net.pt"));
  expect_exactly_equivariant(8, true, 1, 11, 3, false, dir.file("net.pt"));
  expect_exactly_equivariant(16, false, 1, 16, 3, true, dir.file("net.pt"));
}

TEST_F(GroupNetworkTest, C8AndC16FollowTurnsOffTheGridAndPreferNoElement) {
  for (const int n : {8, 16}) {
    SCOPED_TRACE("C" + std::to_string(n));
    build_network(group_spec(n, false, 1, 48, 3, true), dir.file("net.pt"));
    TorchNetwork net(dir.file("net.pt"), "cpu", 1);
    const cv::Mat image = smooth_image(48, 1);
    const Tensor a = run(net, image);
    const int h = n / 8;  // 45 degrees
    const Tensor b = run(net, turn_bilinear(image, 45.0));
    double low = INFINITY, high = -INFINITY;
    for (const float v : a.data) {
      low = std::min(low, double(v));
      high = std::max(high, double(v));
    }
    // The relabeling that fits b best is the one of the turn given.
    int best = -1;
    double best_deviation = INFINITY, given = 0;
    for (int k = 0; k < n; ++k) {
      double deviation = 0;
      for (int j = 0; j < n; ++j) {
        deviation =
            std::max(deviation, std::abs(double(b.data[static_cast<std::size_t>(j)]) -
                                         a.data[static_cast<std::size_t>((j - k + n) % n)]));
      }
      if (k == h)
        given = deviation;
      if (deviation < best_deviation) {
        best_deviation = deviation;
        best = k;
      }
    }
    EXPECT_EQ(best, h);
    EXPECT_LE(given, 0.3 * (high - low)) << "spread " << high - low;

    // A centred Gaussian looks the same at every turn: no element scores higher for it.
    cv::Mat round(48, 48, CV_32F);
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 48; ++x)
        round.at<float>(y, x) = static_cast<float>(
            std::exp(-(std::pow(x - 23.5, 2) + std::pow(y - 23.5, 2)) / (2 * 8.0 * 8.0)));
    const Tensor r = run(net, round);
    double rlow = INFINITY, rhigh = -INFINITY;
    for (const float v : r.data) {
      rlow = std::min(rlow, double(v));
      rhigh = std::max(rhigh, double(v));
    }
    EXPECT_LE(rhigh - rlow, 0.02 * std::max(std::abs(rlow), std::abs(rhigh)))
        << "turn-symmetric input: " << rlow << " to " << rhigh;
  }
}

}  // namespace
}  // namespace eq
