// eq-canon: the canonical pose of each frame, and the transform record that undoes it.
//
// Reads a frame stream, takes the orbit of each frame under the group, scores every element
// (a built-in scorer, or scores another program computed), and writes the best element, the
// canonical image, on stdout; the transform records go to -t FILE, one JSON line per frame.
// With --apply, frames are turned by given records instead. With --records, the input is a
// record stream naming images: the canonical images go under -O DIR and the records, each
// with its transform, to stdout. The work is lib/eq/batch/canon_job.hpp's.
#include "eq/batch/canon_job.hpp"
#include "eq/cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Write the canonical pose of each input frame and its transform record.",
               "eq-canon"};
  eq::batch::CanonOptions options;
  options.add_to(app);

  return eq::run_tool(app, argc, argv, [&] {
    if (options.scoring.list)
      return (eq::ScorerOptions::print_list(), 0);
    options.note_given(app);
    return eq::batch::run_canon(options);
  });
}
