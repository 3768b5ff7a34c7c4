#include "eq/batch/record_stream.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>

#include "eq/batch/ordered_pool.hpp"
#include "eq/batch/progress.hpp"
#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/exit_status.hpp"
#include "eq/io/line_reader.hpp"
#include "eq/json_limits.hpp"

namespace eq::batch {
namespace {

struct Line {
  long number = 0;
  std::string text;
};

struct Outcome {
  long number = 0;
  std::string output;  // the output line, when `error` is empty
  std::string error;
};

}  // namespace

std::string record_root(const std::string& root, const std::string& input) {
  if (!root.empty())
    return root;
  if (input == "-")
    return ".";
  const std::string folder = std::filesystem::path(input).parent_path().string();
  return folder.empty() ? "." : folder;
}

std::string resolve_path(const std::string& root, const std::string& path) {
  if (!path.empty() && path.front() == '/')
    return path;
  return root == "." ? path : root + "/" + path;
}

int run_records(const RecordRun& run, const RecordWork& work, std::FILE* out) {
  io::LineReader lines(run.input);
  const std::string& name = lines.name();
  Progress progress(run.progress, run.total);
  long failures = 0;

  const std::function<std::optional<Line>()> next = [&]() -> std::optional<Line> {
    Line line;
    while (lines.next(line.text, kMaxJsonBytes)) {
      line.number = lines.line_number();
      if (line.text.find_first_not_of(" \t\r") != std::string::npos)
        return line;
    }
    return std::nullopt;
  };
  const std::function<Outcome(Line&, int)> process = [&](Line& line, int worker) {
    Outcome outcome;
    outcome.number = line.number;
    try {
      action::Json record = action::parse_document(line.text, "the record");
      if (!record.is_object())
        throw Error("the record is not a JSON object but " + action::show(record));
      outcome.output = work(record, worker);
    } catch (const Error& e) {
      outcome.error = e.what();
    } catch (const cv::Exception& e) {
      outcome.error = "OpenCV failed: " + e.msg;
    }
    return outcome;
  };
  const std::function<void(Outcome&)> emit = [&](Outcome& outcome) {
    progress.advance();
    if (!outcome.error.empty()) {
      const std::string message =
          name + " line " + std::to_string(outcome.number) + ": " + outcome.error;
      if (!run.keep_going)
        throw Error(message);
      ++failures;
      warn(message);
      return;
    }
    outcome.output += '\n';
    if (std::fwrite(outcome.output.data(), 1, outcome.output.size(), out) !=
            outcome.output.size() ||
        std::fflush(out) != 0) {
      throw Error(std::string("writing output failed: ") + std::strerror(errno));
    }
  };
  if (run.threads > 1)
    lines.allow_interrupt();
  run_in_order<Line, Outcome>(run.threads, 2 * static_cast<std::size_t>(run.threads), next, process,
                              emit, [&] { lines.interrupt(); });
  progress.finish();
  if (failures > 0) {
    warn(std::to_string(failures) + " bad record" + (failures == 1 ? "" : "s") +
         " skipped (--keep-going)");
    return kExitTrouble;
  }
  return kExitSuccess;
}

}  // namespace eq::batch
