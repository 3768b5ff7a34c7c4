#include "eq/process/subprocess.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>

#include "eq/error.hpp"

namespace eq::process {
namespace {

using End = ProcessResult::End;

ProcessResult run(const std::vector<std::string>& argv, ProcessOptions options = {}) {
  return run_process(argv, options);
}

// A policy's failure names the script an interpreter runs, not only the interpreter.
TEST(CheckSubprocess, ProgramNamesTheScriptOfAnInterpreter) {
  EXPECT_EQ(program_name({"./policy.py", "--model", "m.pt"}), "./policy.py");
  EXPECT_EQ(program_name({"/usr/bin/python3", "policy.py", "--x"}), "/usr/bin/python3 policy.py");
  EXPECT_EQ(program_name({"python3.11", "-u", "serve/policy.py"}), "python3.11 serve/policy.py");
  EXPECT_EQ(program_name({"python3", "-m", "pkg.policy", "--x"}), "python3 -m pkg.policy");
  EXPECT_EQ(program_name({"sh", "-c", "exec ./policy"}), "sh");
  EXPECT_EQ(program_name({"bash", "run.sh"}), "bash run.sh");
  EXPECT_EQ(program_name({"/usr/bin/env", "A=1", "node", "p.js"}), "/usr/bin/env node p.js");
  EXPECT_EQ(program_name({"env", "-i", "python3", "-u", "p.py"}), "env python3 p.py");
  EXPECT_EQ(program_name({"python3", "-W", "ignore", "-X", "dev", "p.py"}), "python3 p.py");
  EXPECT_EQ(program_name({"perl", "-e", "print 1"}), "perl");
  EXPECT_EQ(program_name({"python3"}), "python3");
  EXPECT_EQ(program_name({"pythonista", "x"}), "pythonista");
}

TEST(CheckSubprocess, ExecsTheArgumentVectorWithoutAShell) {
  const auto r = run({"/bin/echo", "a  b", "$HOME", ";", "*", "`id`"});
  EXPECT_TRUE(r.succeeded());
  EXPECT_EQ(r.output, "a  b $HOME ; * `id`\n");
}

TEST(CheckSubprocess, LooksTheCommandUpInPath) {
  const auto r = run({"printf", "%s|", "x"});
  EXPECT_TRUE(r.succeeded());
  EXPECT_EQ(r.output, "x|");
}

TEST(CheckSubprocess, FeedsStdin) {
  ProcessOptions options;
  options.input = std::string("hello\0world", 11);
  const auto r = run({"cat"}, options);
  EXPECT_TRUE(r.succeeded());
  EXPECT_EQ(r.output, std::string("hello\0world", 11));
}

TEST(CheckSubprocess, StdinIsDevNullWithoutInput) {
  const auto r = run({"wc", "-c"});
  EXPECT_TRUE(r.succeeded());
  EXPECT_EQ(std::atoi(r.output.c_str()), 0);
}

TEST(CheckSubprocess, BigInputAndOutputAtOnceDoNotDeadlock) {
  ProcessOptions options;
  options.input = std::string(3u << 20, 'x');
  options.max_output = 4u << 20;
  const auto r = run({"cat"}, options);
  EXPECT_TRUE(r.succeeded());
  EXPECT_EQ(r.output.size(), 3u << 20);
}

TEST(CheckSubprocess, AChildThatDoesNotReadItsStdinIsFine) {
  ProcessOptions options;
  options.input = std::string(8u << 20, 'x');
  const auto r = run({"sh", "-c", "echo done"}, options);
  EXPECT_TRUE(r.succeeded());
  EXPECT_EQ(r.output, "done\n");
}

TEST(CheckSubprocess, StdoutIsLimited) {
  ProcessOptions options;
  options.max_output = 1u << 20;
  const auto r = run({"head", "-c", "5000000", "/dev/zero"}, options);
  EXPECT_EQ(r.end, End::output_limit);
  EXPECT_FALSE(r.succeeded());
  EXPECT_EQ(r.output.size(), 1u << 20);
  EXPECT_EQ(r.describe(options), "printed more than 1048576 bytes on standard output");
}

TEST(CheckSubprocess, OutputOfExactlyTheLimitIsAllowed) {
  ProcessOptions options;
  options.max_output = 1000;
  const auto r = run({"head", "-c", "1000", "/dev/zero"}, options);
  EXPECT_TRUE(r.succeeded());
  EXPECT_EQ(r.output.size(), 1000u);
}

TEST(CheckSubprocess, TimeoutKillsTheWholeProcessGroup) {
  ProcessOptions options;
  options.timeout_seconds = 0.3;
  // The grandchildren hold stdout open; only killing the group ends them.
  const auto r = run({"sh", "-c", "sleep 30 & sleep 30; echo late"}, options);
  EXPECT_EQ(r.end, End::timed_out);
  EXPECT_LT(r.seconds, 5.0);
  EXPECT_EQ(r.output, "");
  EXPECT_EQ(r.describe(options), "timed out after 0.3 s");
}

TEST(CheckSubprocess, ReportsACrash) {
  const auto r = run({"sh", "-c", "echo dying >&2; kill -SEGV $$"});
  EXPECT_EQ(r.end, End::signalled);
  EXPECT_EQ(r.code, SIGSEGV);
  EXPECT_FALSE(r.succeeded());
  EXPECT_EQ(r.first_error_line(), "dying");
  EXPECT_NE(r.describe({}).find("killed by signal 11"), std::string::npos);
}

TEST(CheckSubprocess, ReportsANonZeroExitAndTheFirstLineOfStderr) {
  const auto r = run({"sh", "-c", "printf '\\n  \\n  first problem  \\nsecond\\n' >&2; exit 3"});
  EXPECT_EQ(r.end, End::exited);
  EXPECT_EQ(r.code, 3);
  EXPECT_FALSE(r.succeeded());
  EXPECT_EQ(r.first_error_line(), "first problem");
  EXPECT_EQ(r.describe({}), "exited with status 3");
}

TEST(CheckSubprocess, KeepsOnlyTheBeginningOfStderr) {
  ProcessOptions options;
  options.max_error = 100;
  const auto r = run({"sh", "-c", "head -c 300000 /dev/zero | tr '\\0' e >&2; echo ok"}, options);
  EXPECT_TRUE(r.succeeded());
  EXPECT_EQ(r.error.size(), 100u);
  EXPECT_EQ(r.output, "ok\n");
}

TEST(CheckSubprocess, ACommandThatCannotRunIsAnError) {
  try {
    run({"/nonexistent/policy", "x"});
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot run '/nonexistent/policy'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos);
  }
  EXPECT_THROW(run({}), Error);
}

TEST(CheckSubprocess, SetsAndRemovesEnvironmentVariables) {
  ::setenv("EQ_CHECK_TEST_GONE", "inherited", 1);
  ::setenv("EQ_CHECK_TEST_KEPT", "kept", 1);
  ProcessOptions options;
  options.environment = {"EQ_CHECK_TEST_SET=a b=c", "EQ_CHECK_TEST_GONE"};
  const auto r = run({"sh", "-c",
                      "printf '%s|%s|%s' \"$EQ_CHECK_TEST_SET\" \"${EQ_CHECK_TEST_GONE-unset}\" "
                      "\"$EQ_CHECK_TEST_KEPT\""},
                     options);
  EXPECT_EQ(r.output, "a b=c|unset|kept");
}

TEST(CheckSubprocess, TheChildGetsTheDefaultSigpipe) {
  // We ignore SIGPIPE while running; a child that inherited that would see `yes` fail with
  // "Broken pipe" on stderr instead of being ended quietly by the signal.
  const auto r = run({"sh", "-c", "yes | head -c 1 >/dev/null"});
  EXPECT_TRUE(r.succeeded());
  EXPECT_EQ(r.error, "");
}

}  // namespace
}  // namespace eq::process
