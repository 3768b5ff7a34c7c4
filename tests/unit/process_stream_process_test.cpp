// The stream protocol with real child processes: process::StreamProcess (every way a persistent
// child can go wrong), StreamPolicy (frames in the policy format, one JSON line each, the cache,
// the instruction) and eq::CommandScorer's stream mode (one line per orbit).
#include "eq/process/stream_process.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>
#include <thread>

#include "eq/check/policy.hpp"
#include "eq/error.hpp"
#include "eq/orbit.hpp"
#include "eq/score/command_scorer.hpp"
#include "test_support.hpp"

namespace eq::check {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

bool stream_has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string stream_temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("eq-stream-test-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

int lines_of(const std::string& path) {
  const std::string text = read_file(path);
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

process::StreamOptions quick(double timeout = 5.0) {
  process::StreamOptions options;
  options.timeout_seconds = timeout;
  return options;
}

// A child that answers each input line "N" with {"got":"N"}, and runs `script` (sh) before
// answering line `at` (1-based), so that each test misbehaves in its own way.
std::vector<std::string> echo_child(int at = 0, const std::string& script = "") {
  return {"sh", "-c",
          "n=0; while read -r x; do n=$((n + 1)); if [ $n -eq " + std::to_string(at) + " ]; then " +
              (script.empty() ? ":" : script) + "; fi; printf '{\"got\":\"%s\"}\\n' \"$x\"; done"};
}

TEST(CheckStreamProcess, AnswersEachInputWithOneLineAndStartsOnce) {
  const std::string starts = stream_temp_path("starts");
  fs::remove(starts);
  process::StreamProcess child(
      {"sh", "-c",
       "echo $$ >>\"$0\"; while read -r x; do printf '{\"got\":\"%s\"}\\n' \"$x\"; "
       "done",
       starts},
      quick(), "the child 'sh'");
  for (int i = 1; i <= 5; ++i) {
    EXPECT_EQ(child.exchange(std::to_string(i) + "\n", "input " + std::to_string(i)),
              "{\"got\":\"" + std::to_string(i) + "\"}");
  }
  EXPECT_EQ(child.exchanges(), 5);
  child.finish();
  EXPECT_EQ(lines_of(starts), 1);
  fs::remove(starts);
}

TEST(CheckStreamProcess, SkipsBlankLinesAndTrimsTheAnswer) {
  process::StreamProcess child(
      {"sh", "-c", "while read -r x; do printf '\\n  \\r\\n\\t[%s] \\r\\n' \"$x\"; done"}, quick(),
      "the child");
  EXPECT_EQ(child.exchange("7\n", "input 1"), "[7]");
  EXPECT_EQ(child.exchange("8\n", "input 2"), "[8]");
  child.finish();
}

TEST(CheckStreamProcess, ATimeoutKillsTheWholeProcessGroup) {
  const std::string grandchild = stream_temp_path("grandchild");
  process::StreamProcess child(echo_child(2, "sleep 30 & echo $! >\"" + grandchild + "\"; wait"),
                               quick(1.5), "the child 'sh'");
  EXPECT_EQ(child.exchange("1\n", "input 1"), "{\"got\":\"1\"}");
  const auto start = Clock::now();
  const std::string message = test::error_of([&] { child.exchange("2\n", "input 2"); });
  EXPECT_LT(Clock::now() - start, std::chrono::seconds(5));
  EXPECT_TRUE(stream_has(message,
                         "the child 'sh' timed out after 1.5 s on input 2; its process group "
                         "was killed"))
      << message;
  const pid_t pid = std::stoi(read_file(grandchild));
  // Killed: gone, or a zombie that nobody reaps in this container. SIGKILL is delivered
  // asynchronously, so on a loaded machine the grandchild may still be running (state R) for a
  // moment after kill() returned: wait up to 5 s for it to die, but no longer.
  std::string state;
  for (const auto deadline = Clock::now() + std::chrono::seconds(5);;) {
    state.clear();
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    if (stat) {
      std::string skip;
      stat >> skip >> skip >> state;
    }
    if (state.empty() || state == "Z" || Clock::now() > deadline)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(state.empty() || state == "Z") << "the grandchild " << pid << " is " << state;
  EXPECT_TRUE(stream_has(test::error_of([&] { child.exchange("3\n", "input 3"); }),
                         "stopped after an error"));
  fs::remove(grandchild);
}

TEST(CheckStreamProcess, ACrashMidStreamNamesTheInputAndQuotesStderr) {
  process::StreamProcess child(echo_child(3, "echo 'it hurts' >&2; kill -SEGV $$"), quick(),
                               "the child 'sh'");
  child.exchange("1\n", "input 1");
  child.exchange("2\n", "input 2");
  const std::string message = test::error_of([&] { child.exchange("3\n", "input 3"); });
  EXPECT_TRUE(stream_has(message, "the child 'sh' was killed by signal 11 (") &&
              stream_has(message, ") on input 3 before it answered; its stderr says: it hurts"))
      << message;
}

TEST(CheckStreamProcess, AnExitMidStreamIsTrouble) {
  process::StreamProcess child(echo_child(2, "exit 3"), quick(), "the child");
  child.exchange("1\n", "input 1");
  EXPECT_EQ(test::error_of([&] { child.exchange("2\n", "input 2"); }),
            "the child exited with status 3 on input 2 before it answered (nothing on stderr)");
}

TEST(CheckStreamProcess, AMissingLineIsATimeoutOfThatInput) {
  // Lock-step: the next input is not sent before the answer, so a line left out is waited for.
  process::StreamProcess child(
      {"sh", "-c", "n=0; while read -r x; do n=$((n+1)); [ $n -eq 2 ] || echo ok; done"},
      quick(1.5), "the child");
  child.exchange("1\n", "input 1");
  EXPECT_TRUE(stream_has(test::error_of([&] { child.exchange("2\n", "input 2"); }),
                         "the child timed out after 1.5 s on input 2"));
}

TEST(CheckStreamProcess, TwoLinesAtOnceAreTrouble) {
  // One printf, one write: both lines arrive together.
  process::StreamProcess child({"sh", "-c",
                                "n=0; while read -r x; do n=$((n+1)); if [ $n -eq 2 ]; then "
                                "printf '[two]\\n[lines]\\n'; else echo \"[$n]\"; fi; done"},
                               quick(), "the child");
  child.exchange("1\n", "input 1");
  EXPECT_EQ(test::error_of([&] { child.exchange("2\n", "input 2"); }),
            "the child printed two lines for input 2: \"[two]\", then \"[lines]\" (nothing on "
            "stderr)");
}

TEST(CheckStreamProcess, ALateExtraLineIsFoundWhenTheNextInputIsDue) {
  process::StreamProcess child({"sh", "-c",
                                "n=0; while read -r x; do n=$((n+1)); echo \"[$n]\"; "
                                "if [ $n -eq 2 ]; then sleep 0.2; echo '[late]'; fi; done"},
                               quick(), "the child");
  child.exchange("1\n", "input 1");
  EXPECT_EQ(child.exchange("2\n", "input 2"), "[2]");
  usleep(600 * 1000);
  EXPECT_EQ(test::error_of([&] { child.exchange("3\n", "input 3"); }),
            "the child printed \"[late]\" before it was given input 3 (a second line for input "
            "2?) (nothing on stderr)");
}

TEST(CheckStreamProcess, OutputAfterTheLastAnswerIsFoundAtTheEnd) {
  process::StreamProcess child({"sh", "-c", "while read -r x; do echo \"[$x]\"; done; echo bye"},
                               quick(), "the child");
  child.exchange("1\n", "input 1");
  child.exchange("2\n", "input 2");
  EXPECT_EQ(test::error_of([&] { child.finish(); }),
            "the child printed \"bye\" after its answer for input 2, the last input (more lines "
            "than inputs) (nothing on stderr)");
}

TEST(CheckStreamProcess, TheExitAtTheEndMustBeZeroAndInTime) {
  {
    process::StreamProcess child(
        {"sh", "-c", "while read -r x; do echo ok; done; echo done >&2; exit 4"}, quick(),
        "the child");
    child.exchange("1\n", "input 1");
    child.exchange("2\n", "input 2");
    EXPECT_EQ(test::error_of([&] { child.finish(); }),
              "the child exited with status 4 at the end of its input (after 2 inputs); its "
              "stderr says: done");
  }
  {
    process::StreamProcess child(
        {"sh", "-c", "read -r x; echo ok; trap '' TERM; while :; do sleep 1; done"}, quick(1.5),
        "the child");
    child.exchange("1\n", "input 1");
    const auto start = Clock::now();
    EXPECT_EQ(test::error_of([&] { child.finish(); }),
              "the child did not exit within 1.5 s of the end of its input (after 1 input); its "
              "process group was killed (nothing on stderr)");
    EXPECT_LT(Clock::now() - start, std::chrono::seconds(5));
  }
}

TEST(CheckStreamProcess, AnAnswerWithoutNewlineBeforeExitingIsNoAnswer) {
  process::StreamProcess child({"sh", "-c", "read -r x; printf '{\"a\":1}'"}, quick(), "the child");
  EXPECT_EQ(test::error_of([&] { child.exchange("1\n", "input 1"); }),
            "the child exited with status 0 on input 1 before it answered (it printed "
            "\"{\"a\":1}\" without a newline) (nothing on stderr)");
}

TEST(CheckStreamProcess, AChildThatStopsReadingIsTrouble) {
  process::StreamProcess child({"sh", "-c", "exec 0<&-; sleep 0.2"}, quick(), "the child");
  const std::string big(4u << 20, 'x');
  const std::string message = test::error_of([&] { child.exchange(big, "input 1"); });
  EXPECT_TRUE(stream_has(message,
                         "the child exited with status 0 on input 1 before it answered (it "
                         "stopped reading its standard input after "))
      << message;
}

TEST(CheckStreamProcess, AnOverlongLineKillsTheChild) {
  process::StreamOptions options = quick();
  options.max_line = 100;
  process::StreamProcess child({"sh", "-c", "read -r x; while :; do printf 'xxxxxxxxxx'; done"},
                               options, "the child");
  EXPECT_TRUE(
      stream_has(test::error_of([&] { child.exchange("1\n", "input 1"); }),
                 "the child printed more than 100 bytes on standard output without a newline"));
}

TEST(CheckStreamProcess, AFloodOnStderrNeitherBlocksNorReachesTheMessageBeyondItsStart) {
  process::StreamProcess child(
      {"sh", "-c",
       "echo 'first words' >&2; while read -r x; do head -c 300000 /dev/zero | tr "
       "'\\0' e >&2; echo ok; done; exit 1"},
      quick(), "the child");
  for (int i = 1; i <= 4; ++i)
    EXPECT_EQ(child.exchange("x\n", "input " + std::to_string(i)), "ok");
  EXPECT_EQ(child.first_error_line(), "first words");
  EXPECT_TRUE(
      stream_has(test::error_of([&] { child.finish(); }), "; its stderr says: first words"));
}

TEST(CheckStreamProcess, ACommandThatCannotRunIsAnError) {
  EXPECT_TRUE(stream_has(
      test::error_of([] { process::StreamProcess child({"/nonexistent/policy"}, quick(), "p"); }),
      "cannot run '/nonexistent/policy': No such file or directory"));
}

// ---- StreamPolicy ------------------------------------------------------------------------------

cv::Mat stream_image(int seed, int channels = 3) {
  cv::Mat m(6 + seed, 9, CV_8UC(channels));
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

// A Python policy on eqstream.serve(): its answer describes the frame it decoded, so the test
// checks the bytes that went over; it also counts its starts and echoes EQ_INSTRUCTION.
std::vector<std::string> describing_policy(const std::string& starts) {
  const std::string loop = test::source_dir() + "/examples/closedloop";
  return {"/usr/bin/python3", "-c",
          "import os, sys\n"
          "sys.path.insert(0, sys.argv[1])\n"
          "import eqstream\n"
          "open(sys.argv[2], 'a').write('start\\n')\n"
          "sys.exit(eqstream.serve(lambda i: {'shape': list(i.shape), 'sum': int(i.sum()),\n"
          "    'said': os.environ.get('EQ_INSTRUCTION', '(none)')}))\n",
          loop, starts};
}

bool have_numpy() {
  return std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") == 0;
}

TEST(CheckStreamPolicy, GivesEveryImageAsAFrameOfOneLongLivedProcess) {
  if (!have_numpy())
    GTEST_SKIP() << "python3-numpy is not installed";
  const std::string starts = stream_temp_path("policy-starts");
  for (io::Format format : {io::Format::png, io::Format::pnm, io::Format::pam}) {
    fs::remove(starts);
    PolicyCommand command;
    command.argv = describing_policy(starts);
    command.format = format;
    command.instruction = "pick the red block";
    StreamPolicy policy(command);
    EXPECT_EQ(policy.starts(), 0);
    for (int seed = 1; seed <= 4; ++seed) {
      const cv::Mat m = stream_image(seed);
      const auto action = policy.act(m, "'x.png' turned by element " + std::to_string(seed));
      EXPECT_EQ(action["shape"], nlohmann::json({m.rows, m.cols, 3}));
      EXPECT_EQ(action["sum"].get<double>(), cv::sum(m)[0] + cv::sum(m)[1] + cv::sum(m)[2]);
      EXPECT_EQ(action["said"], "pick the red block");
    }
    policy.finish();
    EXPECT_EQ(policy.starts(), 1);
    EXPECT_EQ(policy.runs(), 4);
    EXPECT_EQ(lines_of(starts), 1);
  }
  fs::remove(starts);
}

TEST(CheckStreamPolicy, TheCacheStaysAndNoCacheSendsEveryImage) {
  if (!have_numpy())
    GTEST_SKIP() << "python3-numpy is not installed";
  const std::string starts = stream_temp_path("cache-starts");
  for (bool cache : {true, false}) {
    PolicyCommand command;
    command.argv = describing_policy(starts);
    command.cache = cache;
    StreamPolicy policy(command);
    const auto first = policy.act(stream_image(2), "a");
    EXPECT_EQ(policy.act(stream_image(2), "b"), first);
    policy.act(stream_image(3), "c");
    policy.forget();
    policy.act(stream_image(2), "d");
    policy.finish();
    EXPECT_EQ(policy.runs(), cache ? 3 : 4);
    EXPECT_EQ(policy.cache_hits(), cache ? 1 : 0);
  }
  fs::remove(starts);
}

TEST(CheckStreamPolicy, ALineThatIsNotJsonNamesTheFrame) {
  // Reads PAM frames (without numpy); answers two documents on one line for frame 2.
  PolicyCommand command;
  command.format = io::Format::pam;
  command.argv = {
      "/usr/bin/python3", "-c",
      "import sys\n"
      "inp, n = sys.stdin.buffer, 0\n"
      "while True:\n"
      "    line, h = inp.readline(), {}\n"
      "    if not line: break\n"
      "    while line.strip() != b'ENDHDR':\n"
      "        k, _, v = line.strip().partition(b' '); h[k] = v; line = inp.readline()\n"
      "    inp.read(int(h[b'WIDTH']) * int(h[b'HEIGHT']) * int(h[b'DEPTH']))\n"
      "    n += 1\n"
      "    print('{\"a\":1} {\"b\":2}' if n == 2 else '{}', flush=True)\n"};
  StreamPolicy policy(command);
  EXPECT_EQ(policy.act(stream_image(0), "'a.png' as given").dump(), "{}");
  EXPECT_EQ(
      test::error_of([&] { policy.act(stream_image(1), "'a.png' turned by element 1"); }),
      "the policy '/usr/bin/python3' printed \"{\"a\":1} {\"b\":2}\" on frame 2 ('a.png' turned by "
      "element 1), which is not one JSON document (nothing on stderr)");
}

TEST(CheckStreamPolicy, RefusesTheFileArgument) {
  PolicyCommand command;
  command.argv = {"policy", "{}"};
  EXPECT_TRUE(stream_has(test::error_of([&] { StreamPolicy policy(command); }),
                         "--stream gives the policy its frames on standard input"));
}

TEST(CheckStreamPolicy, ACrashNamesTheFrameAndTheCase) {
  if (!have_numpy())
    GTEST_SKIP() << "python3-numpy is not installed";
  PolicyCommand command;
  command.argv = {"/usr/bin/python3", test::source_dir() + "/examples/closedloop/policy.py",
                  "--null", "--crash-at", "3:7"};
  StreamPolicy policy(command);
  policy.act(stream_image(1), "one");
  policy.act(stream_image(2), "two");
  EXPECT_EQ(
      test::error_of([&] { policy.act(stream_image(3), "'s.png' turned by element 2 (180 deg)"); }),
      "the policy '/usr/bin/python3 " + test::source_dir() +
          "/examples/closedloop/policy.py' exited with status 7 on frame 3 ('s.png' turned by "
          "element 2 (180 deg)) before it answered (nothing on stderr)");
}

// ---- eq::CommandScorer --stream
// ----------------------------------------------------------------------

TEST(CheckStreamScorer, OneLinePerOrbitFromOneProcess) {
  if (!have_numpy())
    GTEST_SKIP() << "python3-numpy is not installed";
  const std::string starts = stream_temp_path("scorer-starts");
  fs::remove(starts);
  const std::string loop = test::source_dir() + "/examples/closedloop";
  // Reads the orbit's 4 frames, answers the sum of each (the first orbit as {"scores": ...}).
  eq::ScorerCommand command{{"/usr/bin/python3", "-c",
                             "import json, sys\n"
                             "sys.path.insert(0, sys.argv[1])\n"
                             "import eqstream\n"
                             "open(sys.argv[2], 'a').write('start\\n')\n"
                             "r = eqstream.FrameReader(sys.stdin.buffer)\n"
                             "n = 0\n"
                             "while True:\n"
                             "    f = [r.read() for _ in range(4)]\n"
                             "    if f[0] is None: break\n"
                             "    s = [int(x.image.astype('int64').sum()) for x in f]\n"
                             "    n += 1\n"
                             "    print(json.dumps({'scores': s} if n == 1 else s), flush=True)\n",
                             loop, starts},
                            5.0,
                            false,
                            io::Format::pam,
                            true};
  eq::CommandScorer scorer(command);
  const OrbitSpec spec = test::make_spec("C4");
  for (int seed = 1; seed <= 3; ++seed) {
    const Orbit orbit(stream_image(seed, 1), spec);
    const std::vector<double> scores = scorer.score(orbit);
    ASSERT_EQ(scores.size(), 4u);
    for (int i = 0; i < 4; ++i)
      EXPECT_EQ(scores[static_cast<std::size_t>(i)], cv::sum(orbit.element(i))[0]) << seed << i;
  }
  scorer.finish();
  EXPECT_EQ(scorer.starts(), 1);
  EXPECT_EQ(scorer.runs(), 3);
  EXPECT_EQ(lines_of(starts), 1);
  fs::remove(starts);
}

TEST(CheckStreamScorer, TroubleNamesTheOrbitAndItsFrames) {
  eq::ScorerCommand command{{"sh", "-c", "sleep 30"}, 0.3, false, io::Format::png, true};
  eq::CommandScorer scorer(command);
  const Orbit orbit(stream_image(1), test::make_spec("C4"));
  EXPECT_TRUE(stream_has(test::error_of([&] { scorer.score(orbit); }),
                         "the scorer 'sh' timed out after 0.3 s on orbit 1 (frames 1 to 4)"));
}

}  // namespace
}  // namespace eq::check
