#pragma once
// The contact sheet: a PNG that shows people where equivariance breaks (eq-check --sheet).
//
// A sheet is a column of rows; a row is a title and a line of tiles; a tile is an image (an
// orbit element g . I) made into a thumbnail of at most kTileSide pixels a side, a caption
// under it ("g=1 90 deg"), an outline, and marks drawn on it in the image's pixel coordinates:
//   selected  a green outline: the canonical element i* of I;
//   failed    a red outline: a property is violated on this case (drawn outside the green one),
//             and the caption in red with "FAIL" after it;
//   marks     pixel points as dots (filled: what was found; rings: what was expected) and
//             planar angles as short arrows from their anchor (a point of the same action, or
//             the tile's centre), in the mark's colour.
// A legend line heads the sheet. Thumbnails are made when a row is added, so memory grows with
// the number of rows, not with the images' size; rows beyond kMaxRows are counted and said in
// the legend but not drawn. Any image the library reads is shown as 8-bit RGB (display_image).
// Drawing and thumbnails go through the imgproc plug-in (eq/imgproc.hpp: draw_text,
// draw_circle, draw_arrow, draw_rectangle, resize); the file is written by the library's PNG
// encoder through an AtomicFile, whole or not at all.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace eq::check {

struct SheetMark {
  enum class Kind { point, arrow };
  Kind kind = Kind::point;
  cv::Point2d at;       // pixel coordinates of the tile's image; the arrow's tail
  double angle = 0.0;   // arrows: radians, CCW as displayed
  cv::Scalar colour;    // RGB
  bool hollow = false;  // a ring (expected) instead of a dot (found)
};

struct SheetTile {
  cv::Mat image;
  std::string caption;
  bool selected = false;
  bool failed = false;
  std::vector<SheetMark> marks;
};

// Colours (RGB) the audits use for marks.
inline const cv::Scalar kFoundColour{255, 64, 64};
inline const cv::Scalar kExpectedColour{255, 255, 255};

class ContactSheet {
 public:
  static constexpr int kTileSide = 144;
  static constexpr int kMaxRows = 48;

  explicit ContactSheet(std::string legend = "");
  void add_row(const std::string& title, const std::vector<SheetTile>& tiles);
  int rows() const { return static_cast<int>(m_rows.size()); }
  int dropped_rows() const { return m_dropped; }

  // The sheet as an 8-bit RGB image.
  cv::Mat render() const;
  // render() as a PNG at `path`, atomically. Throws eq::Error naming the file on failure.
  void write(const std::string& path) const;

 private:
  struct Thumb {
    cv::Mat image;     // 8-bit RGB, at most kTileSide a side
    double scale = 1;  // thumbnail pixels per image pixel
    SheetTile tile;    // caption, outline and marks (its image dropped)
  };
  struct Row {
    std::string title;
    std::vector<Thumb> thumbs;
  };
  std::string m_legend;
  std::vector<Row> m_rows;
  int m_dropped = 0;
};

// An image as 8-bit RGB for display: 16-bit divided by 257, float stretched from its minimum to
// its maximum, grey to RGB, a fourth channel (alpha or height) dropped.
cv::Mat display_image(const cv::Mat& image);

}  // namespace eq::check
