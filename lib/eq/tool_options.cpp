#include "eq/tool_options.hpp"

#include <cmath>
#include <iostream>

#include "eq/error.hpp"

namespace eq {

void OrbitOptions::add_to(CLI::App& app) {
  app.add_option("-g,--group", group, "C<N> or D<N>: the group whose orbit is taken")
      ->capture_default_str();
  app.add_option("--canvas", canvas, "canvas policy: square, keep or diagonal")
      ->capture_default_str();
  app.add_option("--fill", fill, "value of canvas pixels the input does not cover")
      ->capture_default_str();
  app.add_option("--interp", interpolation, "bilinear or nearest, for inexact elements")
      ->capture_default_str();
  app.add_flag("--disk-mask", disk_mask,
               "fill everything outside the disk inscribed in the canvas");
  app.add_option("--translate", translation,
                 "centre the input on the canvas first: none, mass, foreground or peak")
      ->capture_default_str();
}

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

void ScorerOptions::add_to(CLI::App& app) {
  app.add_option("-m,--scorer", scorer, "the scorer (see --list-scorers)")->capture_default_str();
  app.add_option("--tie-tolerance", tie_tolerance, "scores within this of the best are tied")
      ->capture_default_str();
  app.add_flag("--list-scorers", list, "list the scorers and exit");
  app.add_option("--device", device, "where a TorchScript network runs: cpu, cuda or cuda:N")
      ->capture_default_str();
  app.add_option("--intra-threads", intra_threads,
                 "threads of one forward pass of a TorchScript network (per -j worker)")
      ->capture_default_str();
  app.add_flag("--no-probe", no_probe, "use a network without probing it first");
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

void OutputOptions::add_to(CLI::App& app) {
  app.add_option("-o,--format", format, "output image format: png, jpeg, pnm, pam or pfm");
  app.add_option("--max-pixels", max_pixels, "refuse frames of more pixels")->capture_default_str();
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
