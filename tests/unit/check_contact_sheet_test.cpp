#include "eq/check/contact_sheet.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "eq/check/action_marks.hpp"
#include "eq/check/canon_audit.hpp"
#include "eq/score/moments.hpp"
#include "io_support.hpp"
#include "test_support.hpp"

namespace eq::check {
namespace {

cv::Vec3b at(const cv::Mat& sheet, int x, int y) {
  return sheet.at<cv::Vec3b>(y, x);
}

TEST(CheckContactSheet, TilesOutlinesAndMarksLandWhereTheySay) {
  ContactSheet sheet("legend");
  const cv::Mat black(72, 72, CV_8UC3, cv::Scalar(0, 0, 0));  // scale 2 on a 144 tile
  SheetTile plain{black, "g=0", false, false, {}};
  SheetTile chosen{black, "g=1", true, false, {}};
  SheetTile failed{black, "g=2", false, true, {}};
  plain.marks.push_back({SheetMark::Kind::point, {10, 20}, 0.0, {255, 0, 255}, false});
  sheet.add_row("row", {plain, chosen, failed});
  const cv::Mat out = sheet.render();
  ASSERT_EQ(out.type(), CV_8UC3);
  // Layout: gap 10, legend 22, title 20: the first tile's pixel (0, 0) is at (10, 52).
  const int x0 = 10, y0 = 52, cell = ContactSheet::kTileSide + 10;
  EXPECT_EQ(at(out, x0 + 70, y0 + 70), cv::Vec3b(0, 0, 0));  // inside the image
  // The mark: image pixel (10, 20) is thumbnail pixel (2*10.5-0.5, 2*20.5-0.5) ~ (21, 41).
  EXPECT_EQ(at(out, x0 + 21, y0 + 41), cv::Vec3b(255, 0, 255));
  // The selected tile is outlined in green just outside the image; the failed one in red.
  const cv::Vec3b green = at(out, x0 + cell - 1, y0 + 70);
  EXPECT_GT(green[1], 200);
  EXPECT_LT(green[0], 100);
  const cv::Vec3b red = at(out, x0 + 2 * cell - 3, y0 + 70);
  EXPECT_GT(red[0], 200);
  EXPECT_LT(red[1], 100);
  EXPECT_EQ(at(out, x0 - 1, y0 + 70), cv::Vec3b(32, 32, 32));  // the plain tile: no outline

  const std::string path = iotest::temp_dir() + "/sheet.png";
  sheet.write(path);
  cv::Mat back = cv::imread(path, cv::IMREAD_UNCHANGED);
  cv::cvtColor(back, back, cv::COLOR_BGR2RGB);
  EXPECT_TRUE(test::same_bytes(back, out));
}

// A violation at the canonical element must not look like a pass: its red outline stays
// outside the green one, and its caption is red and says FAIL (the raw rows of eq-check
// policy --sheet on scene-a.png failed at the canonical element and showed green only at
// thumbnail scale).
TEST(CheckContactSheet, AFailedCanonicalElementShowsRedOutsideGreenAndInItsCaption) {
  ContactSheet sheet("legend");
  const cv::Mat black(72, 72, CV_8UC3, cv::Scalar(0, 0, 0));
  SheetTile both{black, "g=0", true, true, {}};
  SheetTile chosen{black, "g=1", true, false, {}};
  sheet.add_row("row", {both, chosen});
  const cv::Mat out = sheet.render();
  const int x0 = 10, y0 = 52, cell = ContactSheet::kTileSide + 10;
  const cv::Vec3b green = at(out, x0 - 1, y0 + 70);
  EXPECT_GT(green[1], 200);
  EXPECT_LT(green[0], 100);
  const cv::Vec3b red = at(out, x0 - 5, y0 + 70);
  EXPECT_GT(red[0], 200);
  EXPECT_LT(red[1], 100);
  // The captions, under each tile: count reddish and grey text pixels.
  const auto caption_pixels = [&](int tile, bool reddish) {
    int count = 0;
    for (int y = y0 + ContactSheet::kTileSide; y < y0 + ContactSheet::kTileSide + 18; ++y) {
      for (int x = x0 + tile * cell; x < x0 + tile * cell + ContactSheet::kTileSide; ++x) {
        const cv::Vec3b p = at(out, x, y);
        count += reddish ? (p[0] > 150 && p[1] < 120) : (p[0] > 150 && p[1] > 150);
      }
    }
    return count;
  };
  EXPECT_GT(caption_pixels(0, true), 20);
  EXPECT_EQ(caption_pixels(0, false), 0);
  EXPECT_EQ(caption_pixels(1, true), 0);
  EXPECT_GT(caption_pixels(1, false), 10);
}

TEST(CheckContactSheet, RowsBeyondTheLimitAreCounted) {
  ContactSheet sheet;
  const cv::Mat tiny(1, 1, CV_16UC1, cv::Scalar(65535));
  for (int i = 0; i < ContactSheet::kMaxRows + 3; ++i)
    sheet.add_row("r", {{tiny, "", false, false, {}}});
  EXPECT_EQ(sheet.rows(), ContactSheet::kMaxRows);
  EXPECT_EQ(sheet.dropped_rows(), 3);
}

TEST(CheckContactSheet, DisplayImages) {
  const cv::Mat u16(2, 3, CV_16UC1, cv::Scalar(257 * 10));
  const cv::Mat shown = display_image(u16);
  EXPECT_EQ(shown.type(), CV_8UC3);
  EXPECT_EQ(at(shown, 1, 1), cv::Vec3b(10, 10, 10));
  cv::Mat f(1, 2, CV_32FC1);
  f.at<float>(0, 0) = -1.0f;
  f.at<float>(0, 1) = 3.0f;
  const cv::Mat stretched = display_image(f);
  EXPECT_EQ(at(stretched, 0, 0), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(at(stretched, 1, 0), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(display_image(cv::Mat(2, 2, CV_8UC4, cv::Scalar(1, 2, 3, 4))).at<cv::Vec3b>(0, 0),
            cv::Vec3b(1, 2, 3));
}

TEST(CheckContactSheet, ActionMarksFollowTheSchema) {
  const action::Schema schema = action::Schema::from_shorthands(
      {"/place=pixel_point,order=yx", "/steps/*/xy=pixel_point",
       "/yaw=planar_angle,units=deg,sense=cw", "/push=pixel_vector"});
  const action::Json action = action::Json::parse(
      R"({"place": [5, 9], "steps": [{"xy": [1, 2]}, {"xy": [3, 4]}], "yaw": 90,
          "push": [1, 1]})");
  const auto marks = action_marks(schema, action, {1, 2, 3}, true, {50, 50});
  ASSERT_EQ(marks.size(), 4u);
  EXPECT_EQ(marks[0].at, cv::Point2d(9, 5));  // [row, col]
  EXPECT_EQ(marks[1].at, cv::Point2d(1, 2));
  EXPECT_EQ(marks[2].at, cv::Point2d(3, 4));
  EXPECT_EQ(marks[3].kind, SheetMark::Kind::arrow);
  EXPECT_EQ(marks[3].at, cv::Point2d(9, 5));                // anchored at the first point
  EXPECT_DOUBLE_EQ(marks[3].angle, -std::numbers::pi / 2);  // 90 deg clockwise
  EXPECT_TRUE(marks[3].hollow);
  const auto alone = action_marks(action::Schema::from_shorthands({"/a=planar_angle"}),
                                  action::Json::parse(R"({"a": 0.5})"), {}, false, {7, 8});
  ASSERT_EQ(alone.size(), 1u);
  EXPECT_EQ(alone[0].at, cv::Point2d(7, 8));
}

TEST(CheckContactSheet, TheCanonAuditDrawsOneRowPerImage) {
  MomentsScorer scorer;
  CanonAuditOptions options;
  options.spec = test::make_spec("D4");
  ContactSheet sheet;
  audit_canonicalizer(test::photo_sized("chelsea.png", {60, 40}), "chelsea", options, scorer,
                      &sheet);
  audit_canonicalizer(test::photo_sized("coffee.png", {30, 30}), "coffee", options, scorer, &sheet);
  EXPECT_EQ(sheet.rows(), 2);
  const cv::Mat out = sheet.render();
  EXPECT_EQ(out.cols, 10 + 8 * (ContactSheet::kTileSide + 10));
}

}  // namespace
}  // namespace eq::check
