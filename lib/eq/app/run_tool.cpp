#include "eq/app/run_tool.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <opencv2/core.hpp>

#include "eq/diagnostics.hpp"
#include "eq/error.hpp"
#include "eq/exit_status.hpp"
#include "eq/memory.hpp"

namespace eq::app {
namespace {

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
    std::fprintf(stderr, "%s: writing output failed: %s\n", program_name().c_str(),
                 std::strerror(saved ? saved : errno));
  }
  return ok;
}

}  // namespace

int run_tool(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  set_program_name(app.get_name());
  app.set_version_flag("--version", program_name() + " (eq-tools) " EQ_VERSION);
  if (app.get_footer().empty()) {
    app.footer("With no IMAGE, or when IMAGE is -, read standard input.\nSee " + program_name() +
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
    std::fprintf(stderr, "Try '%s --help' for more information.\n", program_name().c_str());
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

}  // namespace eq::app
