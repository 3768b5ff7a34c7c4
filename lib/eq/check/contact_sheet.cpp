#include "eq/check/contact_sheet.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>  // constants only: the calls go through eq/imgproc.hpp

#include "eq/imgproc.hpp"
#include "eq/io/frame_writer.hpp"

namespace eq::check {
namespace {

constexpr int kGap = 10;          // between tiles and around the sheet
constexpr int kTitleHeight = 20;  // a row's title above its tiles
constexpr int kCaptionHeight = 16;
constexpr int kLegendHeight = 22;
const cv::Scalar kBackground{32, 32, 32};
const cv::Scalar kText{230, 230, 230};
const cv::Scalar kSelected{64, 220, 64};
const cv::Scalar kFailed{255, 40, 40};

void text(cv::Mat& sheet, const std::string& s, cv::Point at, double size = 0.42,
          const cv::Scalar& colour = kText) {
  draw_text(sheet, s, at, size, colour, 1, cv::LINE_AA);
}

cv::Point to_thumb(const cv::Point2d& p, double scale, cv::Point origin) {
  return {origin.x + static_cast<int>(std::lround((p.x + 0.5) * scale - 0.5)),
          origin.y + static_cast<int>(std::lround((p.y + 0.5) * scale - 0.5))};
}

void draw_mark(cv::Mat& sheet, const SheetMark& m, double scale, cv::Point origin) {
  const cv::Point at = to_thumb(m.at, scale, origin);
  if (m.kind == SheetMark::Kind::point) {
    if (m.hollow) {
      draw_circle(sheet, at, 7, m.colour, 2, cv::LINE_AA);
    } else {
      draw_circle(sheet, at, 4, cv::Scalar(0, 0, 0), cv::FILLED, cv::LINE_AA);
      draw_circle(sheet, at, 3, m.colour, cv::FILLED, cv::LINE_AA);
    }
    return;
  }
  // CCW as displayed with y down: the direction (cos t, -sin t).
  const double length = m.hollow ? 26.0 : 20.0;
  const cv::Point tip(at.x + static_cast<int>(std::lround(length * std::cos(m.angle))),
                      at.y - static_cast<int>(std::lround(length * std::sin(m.angle))));
  draw_arrow(sheet, at, tip, m.colour, m.hollow ? 1 : 2, cv::LINE_AA, 0.3);
}

}  // namespace

cv::Mat display_image(const cv::Mat& image) {
  cv::Mat out;
  if (image.depth() == CV_8U) {
    out = image;
  } else if (image.depth() == CV_16U) {
    image.convertTo(out, CV_8U, 1.0 / 257.0);
  } else {
    double lo = 0, hi = 0;
    cv::minMaxLoc(image.reshape(1), &lo, &hi);
    const double span = hi > lo ? hi - lo : 1.0;
    image.convertTo(out, CV_8U, 255.0 / span, -lo * 255.0 / span);
  }
  if (out.channels() == 1) {
    cvt_color(out, out, cv::COLOR_GRAY2RGB);
  } else if (out.channels() == 2) {
    std::vector<cv::Mat> planes;
    cv::split(out, planes);
    cvt_color(planes[0], out, cv::COLOR_GRAY2RGB);
  } else if (out.channels() == 4) {
    cvt_color(out, out, cv::COLOR_RGBA2RGB);
  }
  return out;
}

ContactSheet::ContactSheet(std::string legend) : m_legend(std::move(legend)) {}

void ContactSheet::add_row(const std::string& title, const std::vector<SheetTile>& tiles) {
  if (rows() >= kMaxRows) {
    ++m_dropped;
    return;
  }
  Row row{title, {}};
  for (const SheetTile& tile : tiles) {
    Thumb thumb;
    const cv::Mat shown = display_image(tile.image);
    const int side = std::max(shown.cols, shown.rows);
    thumb.scale = static_cast<double>(kTileSide) / side;
    const cv::Size size(std::max(1, static_cast<int>(std::lround(shown.cols * thumb.scale))),
                        std::max(1, static_cast<int>(std::lround(shown.rows * thumb.scale))));
    // Area averaging when shrinking; nearest when enlarging, so that small images stay crisp.
    resize(shown, thumb.image, size, thumb.scale < 1 ? cv::INTER_AREA : cv::INTER_NEAREST);
    thumb.tile = tile;
    thumb.tile.image.release();
    row.thumbs.push_back(std::move(thumb));
  }
  m_rows.push_back(std::move(row));
}

cv::Mat ContactSheet::render() const {
  std::size_t columns = 1;
  for (const Row& row : m_rows)
    columns = std::max(columns, row.thumbs.size());
  const int cell = kTileSide + kGap;
  const int row_height = kTitleHeight + kTileSide + kCaptionHeight + kGap;
  // Wide enough for the tiles, the legend and every title (texts are never cut off).
  int width = std::max(kGap + static_cast<int>(columns) * cell, 640);
  auto widen_for = [&](const std::string& s, double size) {
    width = std::max(width, 2 * kGap + text_size(s, size, 1).width);
  };
  widen_for(m_legend + " (00 more rows not drawn)", 0.42);
  for (const Row& row : m_rows)
    widen_for(row.title, 0.48);
  const int height = kGap + kLegendHeight + static_cast<int>(m_rows.size()) * row_height + kGap;
  cv::Mat sheet(height, width, CV_8UC3, kBackground);

  std::string legend = m_legend;
  if (m_dropped > 0)
    legend += " (" + std::to_string(m_dropped) + " more rows not drawn)";
  text(sheet, legend, {kGap, kGap + 12});
  int y = kGap + kLegendHeight;
  for (const Row& row : m_rows) {
    text(sheet, row.title, {kGap, y + 14}, 0.48);
    int x = kGap;
    const int tiles_y = y + kTitleHeight;
    for (const Thumb& thumb : row.thumbs) {
      // Centre the thumbnail in its cell.
      const cv::Point origin(x + (kTileSide - thumb.image.cols) / 2,
                             tiles_y + (kTileSide - thumb.image.rows) / 2);
      thumb.image.copyTo(sheet(cv::Rect(origin, thumb.image.size())));
      const cv::Rect box(origin.x - 1, origin.y - 1, thumb.image.cols + 2, thumb.image.rows + 2);
      if (thumb.tile.failed) {
        draw_rectangle(sheet, box - cv::Point(3, 3) + cv::Size(6, 6), kFailed, 3);
      }
      if (thumb.tile.selected)
        draw_rectangle(sheet, box, kSelected, 2);
      for (const SheetMark& mark : thumb.tile.marks)
        draw_mark(sheet, mark, thumb.scale, origin);
      // The caption says it too: at thumbnail scale the red outline of a failed canonical
      // element can pass for part of its green one.
      if (thumb.tile.failed) {
        text(sheet, thumb.tile.caption + " FAIL", {x, tiles_y + kTileSide + 13}, 0.38, kFailed);
      } else {
        text(sheet, thumb.tile.caption, {x, tiles_y + kTileSide + 13}, 0.38);
      }
      x += cell;
    }
    y += row_height;
  }
  return sheet;
}

void ContactSheet::write(const std::string& path) const {
  io::WriteOptions options;
  options.format = io::Format::png;
  io::write_image_file(path, render(), options);
}

}  // namespace eq::check
