// eq-score: the score of every orbit element of each frame, and the element a canonicalizer
// would choose, as one transform record per frame (JSON Lines on stdout). With --records, the
// input is a record stream naming images, and each record comes out with its transform added.
// The work is lib/eq/batch/score_job.hpp's.
#include "eq/batch/score_job.hpp"
#include "eq/cli.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Score every orbit element of each input frame; print one record per frame.",
               "eq-score"};
  eq::batch::ScoreOptions options;
  options.add_to(app);

  return eq::run_tool(app, argc, argv, [&] {
    if (options.scoring.list)
      return (eq::ScorerOptions::print_list(), 0);
    options.validate(app);
    return eq::batch::run_score(options);
  });
}
