#pragma once
// The input images of an audit: every frame of every IMAGE argument, in order, with a label.
//
// Each argument is a file or "-" (standard input, at most once) and may hold a stream of frames
// (io::FrameReader). A file of one frame is labelled by its path ("scene.png"; "-" for stdin);
// the frames of a longer stream by path and 1-based frame number ("stream.pnm#2"). A file that
// holds no frame is an error.

#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "eq/io/frame.hpp"

namespace eq::check {

struct InputFrame {
  std::string label;  // see above
  cv::Mat image;      // RGB order
};

// Throws eq::UsageError when "-" is given twice, eq::Error for unreadable input.
void for_each_frame(const std::vector<std::string>& paths, const io::Limits& limits,
                    const std::function<void(const InputFrame&)>& visit);

}  // namespace eq::check
