// eq-fit's networks (eq/score/network_fit.hpp) on real photographs: the files they write load
// as a torchscript: scorer whose choices agree with the report's identity rate; the same seed
// gives the same bytes; and the bad inputs: too few images (with the count), images of several
// sizes (resized, said once), a loss that is not finite (the epoch named, no file), an
// interrupted run (no file; with checkpoints the last epoch's), options that do not fit.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "eq/error.hpp"
#include "eq/io/png.hpp"
#include "eq/score/network_fit.hpp"
#include "eq/score/onnx.hpp"
#include "eq/score/torch_plugin.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

class NetworkFitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(torch_plugin().loaded()) << torch_plugin().problem;
    ASSERT_TRUE(test::have_skimage()) << "python3-skimage's photographs are needed";
    char name[] = "/tmp/eq-network-fit-XXXXXX";
    m_dir = ::mkdtemp(name);
  }
  void TearDown() override { fs::remove_all(m_dir); }

  // `count` crops of `side` pixels of two photographs, written as PNG files into a folder.
  std::string folder(int count, int side, int odd_side = 0) {
    const std::string path = m_dir + "/images";
    fs::create_directories(path);
    const cv::Mat& astronaut = test::photo("astronaut.png");
    const cv::Mat& chelsea = test::photo("chelsea.png");
    for (int k = 0; k < count; ++k) {
      const cv::Mat& from = k % 2 ? chelsea : astronaut;
      const int s = odd_side > 0 && k == count - 1 ? odd_side : side;
      const cv::Mat crop =
          from(cv::Rect((37 * k) % (from.cols - s), (53 * k) % (from.rows - s), s, s)).clone();
      char name[32];
      std::snprintf(name, sizeof name, "/%03d.png", k);
      std::string png;
      io::encode_png(crop, 1, png);
      std::ofstream(path + name, std::ios::binary) << png;
    }
    return path;
  }
  std::string file(const std::string& name) const { return m_dir + "/" + name; }

  std::string m_dir;
};

NetworkFitOptions small_options(NetworkKind kind, int epochs) {
  NetworkFitOptions o;
  o.kind = kind;
  o.epochs = epochs;
  o.input_size = 24;
  o.width = kind == NetworkKind::gcnn ? 2 : 4;
  o.features = 4;
  o.layers = 2;
  o.kernel = 3;
  o.batch = 4;
  o.progress = false;
  return o;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST_F(NetworkFitTest, TheModelLoadsAsAScorerThatChoosesAsTheReportSays) {
  const std::string images = folder(12, 32);
  for (const NetworkKind kind : {NetworkKind::gcnn, NetworkKind::refcnn}) {
    SCOPED_TRACE(to_string(kind));
    NetworkFitOptions o = small_options(kind, 6);
    o.held_out = 0;
    const OrbitSpec spec = test::make_spec("C4");
    const json report =
        fit_network({images, "", "", {}}, {}, spec, o, file("m.pt"), file("m.json"));
    EXPECT_EQ(report["images"], 12);
    EXPECT_EQ(report["train_images"], 12);
    EXPECT_TRUE(report["held_out_identity_rate"].is_null());
    EXPECT_GT(report["parameters"].get<long>(), 0);
    const json pre = json::parse(bytes_of(file("m.json")));
    EXPECT_EQ(pre["kind"], kind == NetworkKind::gcnn ? "group" : "reference");
    EXPECT_EQ(pre["group"], "C4");
    EXPECT_EQ(pre["input_size"], json::array({24, 24}));

    // The scorer the tools build from the files: images whose identity scores strictly highest
    // are the report's share.
    OnnxScorer scorer(NetworkFormat::torchscript, file("m.pt"), file("m.json"));
    int hits = 0;
    for (const auto& entry : fs::directory_iterator(images)) {
      const std::string png = bytes_of(entry.path().string());
      cv::Mat image;
      io::decode_png(io::ByteSpan(reinterpret_cast<const unsigned char*>(png.data()), png.size()),
                     image);
      const auto s = scorer.score(Orbit(image, spec));
      bool best = true;
      for (std::size_t i = 1; i < s.size(); ++i)
        best = best && s[0] > s[i];
      hits += best ? 1 : 0;
    }
    EXPECT_EQ(hits, std::lround(report["train_identity_rate"].get<double>() * 12));
  }
}

TEST_F(NetworkFitTest, TheSameSeedGivesTheSameBytesAndAnotherSeedOthers) {
  const std::string images = folder(10, 28);
  NetworkFitOptions o = small_options(NetworkKind::gcnn, 3);
  const OrbitSpec spec = test::make_spec("D4");
  fit_network({images, "", "", {}}, {}, spec, o, file("a.pt"), file("a.json"));
  fit_network({images, "", "", {}}, {}, spec, o, file("b.pt"), file("b.json"));
  o.threads = 2;
  fit_network({images, "", "", {}}, {}, spec, o, file("c.pt"), file("c.json"));
  fit_network({images, "", "", {}}, {}, spec, o, file("d.pt"), file("d.json"));
  o.threads = 1;
  o.seed = 2;
  fit_network({images, "", "", {}}, {}, spec, o, file("e.pt"), file("e.json"));
  EXPECT_EQ(bytes_of(file("a.pt")), bytes_of(file("b.pt")));
  EXPECT_EQ(bytes_of(file("a.json")), bytes_of(file("b.json")));
  EXPECT_EQ(bytes_of(file("c.pt")), bytes_of(file("d.pt")));
  EXPECT_NE(bytes_of(file("a.pt")), bytes_of(file("e.pt")));
}

TEST_F(NetworkFitTest, TooFewImagesForTheGroupAreRefusedWithTheCount) {
  const std::string images = folder(6, 24);
  NetworkFitOptions o = small_options(NetworkKind::gcnn, 1);
  o.held_out = 0;
  const std::string e = test::error_of([&] {
    fit_network({images, "", "", {}}, {}, test::make_spec("D4"), o, file("m.pt"), file("m.json"));
  });
  EXPECT_NE(e.find("6 training images (6 read, 0 held out) are too few to train a network for "
                   "D4: it needs at least 8"),
            std::string::npos)
      << e;
  EXPECT_FALSE(fs::exists(file("m.pt")));
  EXPECT_FALSE(fs::exists(file("m.json")));
}

TEST_F(NetworkFitTest, ImagesOfSeveralSizesAreResizedAndSaidOnce) {
  const std::string images = folder(8, 24, 30);
  NetworkFitOptions o = small_options(NetworkKind::gcnn, 1);
  o.held_out = 0;
  o.input_size = 0;  // the first canvas's side
  testing::internal::CaptureStderr();
  const json report =
      fit_network({images, "", "", {}}, {}, test::make_spec("C4"), o, file("m.pt"), file("m.json"));
  const std::string said = testing::internal::GetCapturedStderr();
  EXPECT_EQ(report["input_size"], 24);
  EXPECT_NE(said.find("007.png#1 has a canvas of 30x30"), std::string::npos) << said;
  EXPECT_NE(said.find("resized to the network's input size 24x24 (said once)"), std::string::npos)
      << said;
  EXPECT_EQ(std::count(said.begin(), said.end(), '\n'), 1) << said;
}

TEST_F(NetworkFitTest, ALossThatIsNotFiniteStopsNamingTheEpochAndWritesNothing) {
  const std::string images = folder(8, 24);
  NetworkFitOptions o = small_options(NetworkKind::gcnn, 50);
  o.learning_rate = 1e30;
  const std::string e = test::error_of([&] {
    fit_network({images, "", "", {}}, {}, test::make_spec("C4"), o, file("m.pt"), file("m.json"));
  });
  EXPECT_NE(e.find("the training loss is not a finite number"), std::string::npos) << e;
  EXPECT_NE(e.find(" in epoch "), std::string::npos) << e;
  EXPECT_NE(e.find("no model written"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(file("m.pt")));
  EXPECT_FALSE(fs::exists(file("m.json")));
  for (const auto& entry : fs::directory_iterator(m_dir))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

// SIGINT a moment after the training started: the run stops at its next step.
void interrupt_soon() {
  std::thread([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    ::kill(::getpid(), SIGINT);
  }).detach();
}

TEST_F(NetworkFitTest, AnInterruptedRunWritesNothingOrKeepsTheLastCheckpoint) {
  const std::string images = folder(8, 24);
  NetworkFitOptions o = small_options(NetworkKind::gcnn, 100000);
  interrupt_soon();
  const std::string e = test::error_of([&] {
    fit_network({images, "", "", {}}, {}, test::make_spec("C4"), o, file("m.pt"), file("m.json"));
  });
  EXPECT_NE(e.find("interrupted (SIGINT) in epoch "), std::string::npos) << e;
  EXPECT_NE(e.find("; no model written"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(file("m.pt")));

  o.checkpoints = true;
  interrupt_soon();
  const std::string c = test::error_of([&] {
    fit_network({images, "", "", {}}, {}, test::make_spec("C4"), o, file("m.pt"), file("m.json"));
  });
  EXPECT_NE(c.find("holds the checkpoint of epoch "), std::string::npos) << c;
  ASSERT_TRUE(fs::exists(file("m.pt")));
  EXPECT_NO_THROW(OnnxScorer(NetworkFormat::torchscript, file("m.pt"), file("m.json")));
}

TEST_F(NetworkFitTest, OptionsThatDoNotFitAreRefused) {
  const std::string images = folder(8, 24);
  NetworkFitOptions o = small_options(NetworkKind::gcnn, 1);
  const OrbitSpec spec = test::make_spec("C4");
  EXPECT_NE(test::error_of([&] {
              fit_network({images, "", "", {}}, {}, spec, o, file("m.json"), file("pre.json"));
            }).find("a network's model is a TorchScript file"),
            std::string::npos);
  o.kernel = 4;
  EXPECT_NE(test::error_of([&] {
              fit_network({images, "", "", {}}, {}, spec, o, file("m.pt"), file("m.json"));
            }).find("--kernel must be odd, not 4"),
            std::string::npos);
  o.kernel = 3;
  o.channels = "rbg";
  EXPECT_NE(test::error_of([&] {
              fit_network({images, "", "", {}}, {}, spec, o, file("m.pt"), file("m.json"));
            }).find("--channels must be grey, rgb or bgr, not 'rbg'"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(file("m.pt")));
}

}  // namespace
}  // namespace eq
