// The pieces of record streams: --image-field parsing, output names, roots, the progress line
// and the cheap line count behind its ETA.
#include <gtest/gtest.h>

#include "eq/batch/image_fields.hpp"
#include "eq/batch/progress.hpp"
#include "eq/batch/record_stream.hpp"
#include "eq/error.hpp"
#include "io_support.hpp"
#include "test_support.hpp"

namespace {

using eq::test::error_of;
namespace batch = eq::batch;

TEST(BatchRecords, ImageFields) {
  const auto fields = batch::parse_image_fields({});
  ASSERT_EQ(fields.size(), 1u);
  EXPECT_EQ(fields[0].pointer.to_string(), "/image");
  EXPECT_FALSE(fields[0].interpolation);

  const auto two = batch::parse_image_fields({"/obs/rgb", "/obs/height,interp=nearest"});
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[1].pointer.to_string(), "/obs/height");
  EXPECT_EQ(two[1].interpolation, eq::Interpolation::nearest);

  EXPECT_EQ(error_of([] {
              batch::parse_image_fields({"/a", "/a"});
            }),
            "--image-field '/a' is given twice");
  EXPECT_EQ(error_of([] { batch::parse_image_fields({"/a,interp=cubic"}); }),
            "unknown interpolation 'cubic'; known: bilinear, nearest");
  EXPECT_THROW(batch::parse_image_fields({"/steps/*"}), eq::UsageError);
  EXPECT_THROW(batch::parse_image_fields({""}), eq::UsageError);
  EXPECT_THROW(batch::parse_image_fields({"image"}), eq::UsageError);
}

TEST(BatchRecords, ImagePath) {
  const auto fields = batch::parse_image_fields({"/obs/rgb"});
  const auto record = eq::action::Json::parse(R"({"obs": {"rgb": "a/1.png", "n": 3}})");
  EXPECT_EQ(batch::image_path(record, fields[0]), "a/1.png");
  const auto number = eq::action::Json::parse(R"({"obs": {"rgb": 3}})");
  EXPECT_EQ(error_of([&] { batch::image_path(number, fields[0]); }),
            "the record's /obs/rgb is not an image path but 3");
  const auto missing = eq::action::Json::parse(R"({"obs": {}})");
  EXPECT_EQ(error_of([&] { batch::image_path(missing, fields[0]); }).substr(0, 26),
            "the record has no /obs/rgb");
}

TEST(BatchRecords, OutputNames) {
  using eq::io::Format;
  EXPECT_EQ(batch::output_name("rgb/0001.png", ".", Format::png), "rgb/0001.png");
  EXPECT_EQ(batch::output_name("rgb/0001.JPG", ".", Format::png), "rgb/0001.png");
  EXPECT_EQ(batch::output_name("rgb/0001.jpeg", ".", Format::jpeg), "rgb/0001.jpeg");
  EXPECT_EQ(batch::output_name("d/x.pgm", ".", Format::pnm), "d/x.pgm");
  EXPECT_EQ(batch::output_name("d/x.tif", ".", Format::png), "d/x.png");
  EXPECT_EQ(batch::output_name("d/x.png", ".", Format::pam), "d/x.pam");
  EXPECT_EQ(batch::output_name("./d/../x.pfm", ".", Format::pfm), "x.pfm");
  EXPECT_EQ(batch::output_name("/data/set/rgb/1.png", "/data/set/", Format::png), "rgb/1.png");
  EXPECT_EQ(error_of([] { batch::output_name("/elsewhere/1.png", "/data", Format::png); }),
            "the image '/elsewhere/1.png' is outside the root '/data', so it has no name under "
            "the output folder");
  EXPECT_EQ(error_of([] { batch::output_name("../1.png", "/data", Format::png); }),
            "the image '../1.png' leaves the root '/data', so it has no name under the output "
            "folder");
}

TEST(BatchRecords, Roots) {
  EXPECT_EQ(batch::record_root("", "-"), ".");
  EXPECT_EQ(batch::record_root("", "recs.jsonl"), ".");
  EXPECT_EQ(batch::record_root("", "/data/set/recs.jsonl"), "/data/set");
  EXPECT_EQ(batch::record_root("/root", "/data/set/recs.jsonl"), "/root");
  EXPECT_EQ(batch::resolve_path(".", "a.png"), "a.png");
  EXPECT_EQ(batch::resolve_path("/data", "a.png"), "/data/a.png");
  EXPECT_EQ(batch::resolve_path("/data", "/abs/a.png"), "/abs/a.png");
}

TEST(BatchRecords, ProgressLine) {
  const std::string known = batch::Progress::line(1200, 5000, 4.0);
  EXPECT_NE(known.find(": 1200/5000 frames, 300 frames/s, ETA 0:13"), std::string::npos) << known;
  const std::string unknown = batch::Progress::line(50, std::nullopt, 0.5);
  EXPECT_NE(unknown.find(": 50 frames, 100 frames/s"), std::string::npos) << unknown;
  EXPECT_EQ(unknown.find("ETA"), std::string::npos);
  const std::string hours = batch::Progress::line(1, 100000, 1.0);
  EXPECT_NE(hours.find("ETA 27:46:39"), std::string::npos) << hours;
}

TEST(BatchRecords, CountLines) {
  const std::string dir = eq::iotest::temp_dir();
  eq::iotest::write_file(dir + "/r.jsonl", "{}\n\n  \n{}\n{}");
  EXPECT_EQ(batch::count_lines(dir + "/r.jsonl"), 3);
  eq::iotest::write_file(dir + "/e.jsonl", "");
  EXPECT_EQ(batch::count_lines(dir + "/e.jsonl"), 0);
  EXPECT_FALSE(batch::count_lines("-"));
  EXPECT_FALSE(batch::count_lines(dir + "/none"));
  EXPECT_FALSE(batch::count_lines(dir));
}

}  // namespace
