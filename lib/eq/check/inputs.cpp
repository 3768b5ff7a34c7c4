#include "eq/check/inputs.hpp"

#include <algorithm>
#include <optional>
#include <utility>

#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"

namespace eq::check {

void for_each_frame(const std::vector<std::string>& paths, const io::Limits& limits,
                    const std::function<void(const InputFrame&)>& visit) {
  if (std::count(paths.begin(), paths.end(), "-") > 1) {
    throw UsageError("standard input ('-') can be read only once");
  }
  for (const std::string& path : paths) {
    io::FrameReader reader(path, limits);
    std::optional<io::Frame> frame = reader.next();
    if (!frame)
      throw Error(reader.name() + " holds no image");
    std::optional<io::Frame> following = reader.next();
    const bool stream = following.has_value();
    for (int number = 1; frame; ++number) {
      visit({stream ? path + "#" + std::to_string(number) : path, frame->image});
      frame = std::exchange(following, std::nullopt);
      if (frame)
        following = reader.next();
    }
  }
}

}  // namespace eq::check
