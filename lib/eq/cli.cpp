#include "eq/cli.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <opencv2/core.hpp>

#include "eq/error.hpp"
#include "eq/exit_status.hpp"
#include "eq/memory.hpp"

namespace eq {
namespace {

std::string g_program_name = "eq";

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// Flushes and closes stdout; false when that (or an earlier write) failed, said on stderr when
// `report` (a tool that already failed has said why: one line, not two).
bool close_stdout(bool report = true) {
  bool ok = std::fflush(stdout) == 0 && !std::ferror(stdout);
  std::cout.flush();
  ok = ok && !std::cout.fail();
  int saved = errno;
  if (std::fclose(stdout) != 0)
    ok = false;
  if (!ok && report) {
    std::fprintf(stderr, "%s: writing output failed: %s\n", g_program_name.c_str(),
                 std::strerror(saved ? saved : errno));
  }
  return ok;
}

}  // namespace

const std::string& program_name() {
  return g_program_name;
}

void warn(const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", g_program_name.c_str(), message.c_str());
}

std::string did_you_mean(const std::string& given, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_distance = 3;  // suggest only near misses
  for (const auto& name : known) {
    std::size_t d = edit_distance(given, name);
    if (d < best_distance) {
      best_distance = d;
      best = name;
    }
  }
  return best.empty() ? "" : " (did you mean " + quote(best) + "?)";
}

int run_tool(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  g_program_name = app.get_name();
  app.set_version_flag("--version", g_program_name + " (eq-tools) " EQ_VERSION);
  if (app.get_footer().empty()) {
    app.footer("With no IMAGE, or when IMAGE is -, read standard input.\nSee " + g_program_name +
               "(1) and eq(7).");
  }
  // OpenCV must not print its own error banners on stderr; we print one line per error.
  cv::redirectError([](int, const char*, const char*, const char*, int, void*) { return 0; });
  keep_freed_memory();
  int status = kExitSuccess;
  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForAllHelp&) {
      std::cout << app.help("", CLI::AppFormatMode::All);
      return close_stdout() ? kExitSuccess : kExitTrouble;
    } catch (const CLI::CallForHelp&) {
      std::cout << app.help();
      return close_stdout() ? kExitSuccess : kExitTrouble;
    } catch (const CLI::CallForVersion& e) {
      std::cout << e.what() << "\n";
      return close_stdout() ? kExitSuccess : kExitTrouble;
    } catch (const CLI::ParseError& e) {
      throw UsageError(e.what());
    }
    status = body();
  } catch (const UsageError& e) {
    warn(e.what());
    std::fprintf(stderr, "Try '%s --help' for more information.\n", g_program_name.c_str());
    return kExitTrouble;
  } catch (const Error& e) {
    warn(e.what());
    close_stdout(false);
    return kExitTrouble;
  } catch (const cv::Exception& e) {
    warn("OpenCV failed: " + e.msg);
    close_stdout(false);
    return kExitTrouble;
  } catch (const std::bad_alloc&) {
    warn("out of memory");
    return kExitTrouble;
  } catch (const std::exception& e) {
    warn(std::string("internal error: ") + e.what());
    return kExitTrouble;
  }
  if (!close_stdout())
    return kExitTrouble;
  return status;
}

}  // namespace eq
