#pragma once
// The input images of an audit: every frame of every IMAGE argument, then every image a record
// stream names, in order, each with a label.
//
// Each IMAGE argument is a file or "-" (standard input, at most once) and may hold a stream of
// frames (io::FrameReader). A file of one frame is labelled by its path ("scene.png"; "-" for
// stdin); the frames of a longer stream by path and 1-based frame number ("stream.pnm#2"). A
// file that holds no frame is an error.
//
// A record stream (--records FILE; conventions section 6, man eq(7) "RECORD STREAMS") is JSON
// Lines, one object per frame, that names its image by path in the member the image field
// points at (a JSON Pointer, default "/image"); other members are ignored. A relative path is
// taken against --root when one is given, else against the folder of the record file (the
// current folder for standard input). Such an image is labelled by the path as the record
// writes it. A record without the field, or whose image cannot be read, is an error naming the
// record file and its line.

#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eq/io/frame.hpp"

namespace eq::check {

inline constexpr const char* kDefaultImageField = "/image";

struct InputSet {
  std::vector<std::string> paths;  // IMAGE arguments
  std::string records;             // a record stream, or empty
  std::string root;                // folder for relative paths in records, or empty
  std::string image_field = kDefaultImageField;
};

struct InputFrame {
  std::string label;  // see above
  cv::Mat image;      // RGB order
};

// Throws eq::UsageError when "-" is given twice, eq::Error for unreadable input.
void for_each_frame(const std::vector<std::string>& paths, const io::Limits& limits,
                    const std::function<void(const InputFrame&)>& visit);

// Every frame of `inputs.paths`, then every image of `inputs.records` (see above). Throws
// eq::UsageError when "-" is read twice (a path and the records) or the image field is not a
// JSON Pointer, eq::Error for unreadable input.
void for_each_input(const InputSet& inputs, const io::Limits& limits,
                    const std::function<void(const InputFrame&)>& visit);

// Throws eq::UsageError unless `field` is a JSON Pointer to a member ("/image", "/obs/rgb").
void check_image_field(const std::string& field);

// The file a record names: `path` itself when absolute, else `path` under `root` when that is
// given, else under the folder of `record_file` (the current folder for "-").
std::string resolve_record_path(const std::string& path, const std::string& record_file,
                                const std::string& root);

// The string member `field` (a JSON Pointer) of `record`; nothing when it is absent or not a
// non-empty string.
std::optional<std::string> string_member(const nlohmann::json& record, const std::string& field);

// Reads one image file whole: the first frame of `path`. Throws eq::Error when it holds none.
cv::Mat read_image(const std::string& path, const io::Limits& limits);

}  // namespace eq::check
