// The application layer's runs, called as a program would call them, without a command line:
// eq-orbit's frame stream and folder outputs against the plain-loop oracle of test_support
// (oracle_exact), its option checks, and eq-fit's model file and report.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "eq/app/fit.hpp"
#include "eq/app/orbit.hpp"
#include "eq/error.hpp"
#include "io_support.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

namespace fs = std::filesystem;

// An 8-bit RGB image as a binary PPM file, bytes in memory order (no eq::io involved).
std::string ppm_bytes(const cv::Mat& rgb) {
  std::string bytes =
      "P6\n" + std::to_string(rgb.cols) + " " + std::to_string(rgb.rows) + "\n255\n";
  for (int y = 0; y < rgb.rows; ++y)
    bytes.append(reinterpret_cast<const char*>(rgb.ptr(y)), rgb.cols * 3);
  return bytes;
}

// The frames of a stream of binary PPMs whose headers are "P6\nW H\n255\n", as eq-orbit -o pnm
// writes them.
std::vector<cv::Mat> parse_ppms(const std::string& bytes) {
  std::vector<cv::Mat> frames;
  std::istringstream in(bytes);
  std::string magic;
  int w = 0, h = 0, max = 0;
  while (in >> magic >> w >> h >> max) {
    in.get();
    cv::Mat frame(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y)
      in.read(reinterpret_cast<char*>(frame.ptr(y)), w * 3);
    frames.push_back(frame);
  }
  return frames;
}

// Runs eq-orbit's run into a temporary file and returns what it wrote.
std::string run_orbit_output(const app::OrbitToolOptions& options) {
  std::FILE* out = std::tmpfile();
  EXPECT_EQ(app::run_orbit(options, out), 0);
  std::fflush(out);
  std::rewind(out);
  std::string bytes;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, out))
    bytes.append(buffer, n);
  std::fclose(out);
  return bytes;
}

TEST(AppOrbit, StreamsTheOrbitAsTheOracleTurnsIt) {
  const std::string dir = iotest::temp_dir();
  for (const cv::Size size : {cv::Size(3, 5), cv::Size(1, 1), cv::Size(6, 4)}) {
    for (const std::string group : {"C4", "D4", "C2"}) {
      const cv::Mat image = test::random_image(size, CV_8UC3, 11);
      const std::string input = dir + "/in.ppm";
      iotest::write_file(input, ppm_bytes(image));
      app::OrbitToolOptions options;
      options.orbit.group = group;
      options.output.format = "pnm";
      options.input = input;
      const std::vector<cv::Mat> frames = parse_ppms(run_orbit_output(options));
      const Group g = Group::parse(group);
      ASSERT_EQ(static_cast<int>(frames.size()), g.order()) << group << " " << size;
      for (int i = 0; i < g.order(); ++i) {
        EXPECT_TRUE(test::same_bytes(frames[i], test::oracle_exact(image, g, i)))
            << group << " element " << i << " of " << size;
      }
    }
  }
}

TEST(AppOrbit, WritesFilesAndTheirIndexIntoAFolder) {
  const std::string dir = iotest::temp_dir();
  const cv::Mat image = test::random_image({3, 5}, CV_8UC3, 5);
  iotest::write_file(dir + "/in.ppm", ppm_bytes(image) + ppm_bytes(image.t()));
  fs::create_directory(dir + "/out");
  app::OrbitToolOptions options;
  options.orbit.group = "C4";
  options.output.format = "pnm";
  options.input = dir + "/in.ppm";
  options.out_dir = dir + "/out";
  for (const bool overwrite : {false, true}) {  // the second run replaces the files
    options.overwrite = overwrite;
    std::istringstream index(run_orbit_output(options));
    std::string line;
    int lines = 0;
    while (std::getline(index, line)) {
      const nlohmann::json record = nlohmann::json::parse(line);
      const int frame = record.at("frame").get<int>(), element = record.at("element").get<int>();
      EXPECT_EQ(record.at("path").get<std::string>(),
                "orbit-" + std::to_string(frame) + "-" + std::to_string(element) + ".pnm");
      const std::vector<cv::Mat> file =
          parse_ppms(iotest::read_file(dir + "/out/" + record.at("path").get<std::string>()));
      ASSERT_EQ(file.size(), 1u);
      const cv::Mat input = frame == 1 ? image : cv::Mat(image.t());
      EXPECT_TRUE(test::same_bytes(file[0], test::oracle_exact(input, Group::parse("C4"), element)))
          << line;
      ++lines;
    }
    EXPECT_EQ(lines, 8);
  }
}

TEST(AppOrbit, RefusesOptionsThatCannotWorkBeforeReading) {
  app::OrbitToolOptions options;
  options.input = "/nonexistent/in.ppm";
  options.index_path = "-";
  EXPECT_NE(test::error_of([&] { app::run_orbit(options); }).find("--index - would mix"),
            std::string::npos);
  options.index_path.clear();
  options.overwrite = true;
  EXPECT_EQ(test::error_of([&] { options.validate(); }), "--overwrite needs -O DIR");
  options.overwrite = false;
  options.out_dir = "/nonexistent";
  EXPECT_EQ(test::error_of([&] { app::run_orbit(options); }),
            "the output folder '/nonexistent' does not exist");
  options.orbit.group = "E4";
  EXPECT_NE(test::error_of([&] { app::run_orbit(options); }).find("unknown group 'E4'"),
            std::string::npos);
}

TEST(AppFit, WritesTheModelAndReportsTheFit) {
  const std::string dir = iotest::temp_dir();
  fs::create_directory(dir + "/upright");
  for (unsigned i = 0; i < 12; ++i) {
    // Bright at the top, dark at the bottom, with noise: an "up" the fit can learn.
    cv::Mat image = test::random_image({16, 16}, CV_8UC3, 100 + i);
    for (int y = 0; y < 8; ++y)
      image.row(y).setTo(cv::Scalar(230, 230, 230));
    iotest::write_file(dir + "/upright/" + std::to_string(i) + ".ppm", ppm_bytes(image));
  }
  app::FitToolOptions options;
  options.orbit.group = "C4";
  options.inputs.images = dir + "/upright";
  options.model_path = dir + "/model.json";
  options.features.cells = 0;
  options.features.thumbnail = 4;
  std::FILE* out = std::tmpfile();
  ASSERT_EQ(app::run_fit(options, out), 0);
  std::rewind(out);
  char buffer[65536];
  const std::size_t n = std::fread(buffer, 1, sizeof buffer, out);
  std::fclose(out);
  const nlohmann::json report = nlohmann::json::parse(std::string(buffer, n));
  EXPECT_EQ(report.at("model"), options.model_path);
  EXPECT_EQ(report.at("group"), "C4");
  EXPECT_TRUE(fs::is_regular_file(options.model_path));
  const nlohmann::json model = nlohmann::json::parse(iotest::read_file(options.model_path));
  EXPECT_EQ(model.at("group"), "C4");

  options.inputs.records = "-";
  EXPECT_EQ(test::error_of([&] { options.validate(); }),
            "give the images as INPUT or as --records FILE, not both");
  options.inputs.records.clear();
  options.model_path.clear();
  EXPECT_EQ(test::error_of([&] { options.validate(); }), "--model FILE is required");
}

}  // namespace
}  // namespace eq
