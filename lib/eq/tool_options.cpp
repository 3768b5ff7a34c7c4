#include "eq/tool_options.hpp"

#include <cmath>
#include <iostream>

#include "eq/error.hpp"

namespace eq {

OrbitSpec OrbitOptions::spec() const {
  OrbitSpec s;
  s.group = Group::parse(group);
  s.canvas = parse_canvas_policy(canvas);
  if (!std::isfinite(fill))
    throw UsageError("--fill must be a finite number");
  s.fill = fill;
  s.interpolation = parse_interpolation(interpolation);
  s.disk_mask = disk_mask;
  s.translation = parse_translation(translation);
  return s;
}

std::unique_ptr<Scorer> ScorerOptions::make() const {
  if (!(tie_tolerance >= 0) || !std::isfinite(tie_tolerance)) {
    throw UsageError("--tie-tolerance must be a finite number >= 0, not " +
                     std::to_string(tie_tolerance));
  }
  if (intra_threads < 1 || intra_threads > 1024) {
    throw UsageError("--intra-threads must be between 1 and 1024, not " +
                     std::to_string(intra_threads));
  }
  NetworkSettings settings;
  settings.device = device;
  settings.threads = intra_threads;
  settings.probe = !no_probe;
  return make_scorer(scorer, settings);
}

void ScorerOptions::print_list() {
  for (const auto& [name, description] : scorer_catalogue()) {
    std::cout << name << "\t" << description << "\n";
  }
}

io::Limits OutputOptions::limits() const {
  if (!format.empty())
    io::parse_format(format);
  if (max_pixels < 1)
    throw UsageError("--max-pixels must be at least 1");
  io::Limits l;
  l.max_pixels = static_cast<std::uint64_t>(max_pixels);
  return l;
}

io::Format OutputOptions::format_for(io::Format input, const cv::Mat& image) const {
  // An explicit format is kept, so that encoding says plainly when it cannot hold the image.
  return format.empty() ? io::output_format(input, image) : io::parse_format(format);
}

}  // namespace eq
