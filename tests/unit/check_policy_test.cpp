#include "eq/check/policy.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <limits>
#include <opencv2/core.hpp>

#include "eq/error.hpp"
#include "eq/io/frame_reader.hpp"

namespace eq::check {
namespace {

namespace fs = std::filesystem;

cv::Mat policy_image() {
  cv::Mat m(5, 7, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

PolicyCommand command(std::vector<std::string> argv) {
  PolicyCommand c;
  c.argv = std::move(argv);
  return c;
}

std::string policy_temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("eq-check-test-" + std::to_string(::getpid()) + name))
      .string();
}

// The message of the eq::Error that `f` throws ("" when it does not throw).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool policy_has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(CheckPolicy, GivesTheImageOnStdinAndReadsOneJsonAction) {
  const std::string copy = policy_temp_path("stdin.png");
  CommandPolicy policy(command({"sh", "-c", "cat > \"$0\"; echo ' {\"pick\": [1, 2]} '", copy}));
  const auto action = policy.act(policy_image(), "'x.png' as given");
  EXPECT_EQ(action.dump(), R"({"pick":[1,2]})");
  EXPECT_TRUE(same(io::read_image_file(copy).image, policy_image()));
  EXPECT_EQ(policy.runs(), 1);
  fs::remove(copy);
}

TEST(CheckPolicy, ThePlaceholderArgumentIsAFileAndStdinIsEmpty) {
  const std::string copy = policy_temp_path("file.pnm");
  std::string folder;
  {
    PolicyCommand c = command({"sh", "-c",
                               "cp \"$1\" \"$0\" && printf '{\"path\":\"%s\",\"stdin\":%s}' \"$1\" "
                               "\"$(wc -c)\"",
                               copy, "{}"});
    c.format = io::Format::pnm;
    CommandPolicy policy(c);
    const auto action = policy.act(policy_image(), "'x.png' as given");
    const std::string path = action["path"].get<std::string>();
    EXPECT_EQ(fs::path(path).filename(), "image.pnm");
    EXPECT_EQ(action["stdin"], 0);
    EXPECT_TRUE(same(io::read_image_file(copy).image, policy_image()));
    folder = fs::path(path).parent_path().string();
    EXPECT_TRUE(fs::exists(folder));
  }
  EXPECT_FALSE(fs::exists(folder));  // removed with the policy
  fs::remove(copy);
}

TEST(CheckPolicy, SendsTheChosenFormat) {
  // The first two bytes in hex: "\x89P" for PNG, "P6" for PPM, "P7" for PAM.
  for (auto [format, magic] :
       {std::pair{io::Format::png, "8950"}, {io::Format::pnm, "5036"}, {io::Format::pam, "5037"}}) {
    PolicyCommand c =
        command({"sh", "-c", "printf '\"%s\"' \"$(head -c 2 | od -An -tx1 | tr -d ' \\n')\""});
    c.format = format;
    CommandPolicy policy(c);
    EXPECT_EQ(policy.act(policy_image(), "x"), magic);
  }
}

TEST(CheckPolicy, PassesTheInstructionInTheEnvironment) {
  ::setenv("EQ_INSTRUCTION", "stale", 1);
  PolicyCommand c = command({"sh", "-c", "printf '\"%s\"' \"${EQ_INSTRUCTION-unset}\""});
  CommandPolicy without(c);
  EXPECT_EQ(without.act(policy_image(), "x"), "unset");
  c.instruction = "put the \"red\" block left";
  // The policy sees the text exactly, byte for byte.
  PolicyCommand echo = command({"sh", "-c", "printf '%s' \"$EQ_INSTRUCTION\" | wc -c"});
  echo.instruction = c.instruction;
  CommandPolicy counting(echo);
  EXPECT_EQ(counting.act(policy_image(), "x"), c.instruction->size());
  ::unsetenv("EQ_INSTRUCTION");
}

TEST(CheckPolicy, TroubleNamesTheCaseAndQuotesStderr) {
  const std::string where = "'scene.png' turned by element 3 (270 deg)";
  auto run = [&](std::vector<std::string> argv, double timeout = 10.0) {
    PolicyCommand c = command(std::move(argv));
    c.timeout_seconds = timeout;
    CommandPolicy policy(c);
    return error_of([&] { policy.act(policy_image(), where); });
  };
  const std::string exit = run({"sh", "-c", "cat >/dev/null; echo 'model not found' >&2; exit 3"});
  EXPECT_TRUE(policy_has(exit, "the policy 'sh' exited with status 3 on " + where)) << exit;
  EXPECT_TRUE(policy_has(exit, "its stderr says: model not found")) << exit;

  const std::string crash = run({"sh", "-c", "kill -SEGV $$"});
  EXPECT_TRUE(policy_has(crash, "killed by signal 11")) << crash;
  EXPECT_TRUE(policy_has(crash, where)) << crash;

  const std::string slow = run({"sleep", "10"}, 0.2);
  EXPECT_TRUE(policy_has(slow, "the policy 'sleep' timed out after 0.2 s on " + where)) << slow;

  const std::string text = run({"sh", "-c", "echo 'pick: 3, 4'"});
  EXPECT_TRUE(
      policy_has(text, "printed \"pick: 3, 4\" on " + where + ", which is not one JSON document"))
      << text;
  const std::string two = run({"sh", "-c", "echo '{} {}'"});
  EXPECT_TRUE(policy_has(two, "not one JSON document")) << two;
  const std::string nothing = run({"true"});
  EXPECT_TRUE(policy_has(nothing, "printed no action on " + where)) << nothing;
  const std::string flood = run({"head", "-c", "2000000", "/dev/zero"});
  EXPECT_TRUE(policy_has(flood, "printed more than 1048576 bytes")) << flood;
  const std::string missing = run({"/nonexistent/policy"});
  EXPECT_TRUE(policy_has(missing, "cannot run '/nonexistent/policy'")) << missing;
}

TEST(CheckPolicy, RemembersAnswersWithinAnOrbit) {
  CommandPolicy cached(command({"sh", "-c", "cat >/dev/null; echo $$"}));
  const auto first = cached.act(policy_image(), "x");
  EXPECT_EQ(cached.act(policy_image(), "y"), first);
  EXPECT_EQ(cached.runs(), 1);
  EXPECT_EQ(cached.cache_hits(), 1);
  cv::Mat other = policy_image();
  other.at<cv::Vec3b>(0, 0)[0] ^= 1;
  EXPECT_NE(cached.act(other, "z"), first);
  cached.forget();
  EXPECT_NE(cached.act(policy_image(), "x"), first);
  EXPECT_EQ(cached.runs(), 3);

  PolicyCommand c = command({"sh", "-c", "cat >/dev/null; echo 1"});
  c.cache = false;
  CommandPolicy uncached(c);
  uncached.act(policy_image(), "x");
  uncached.act(policy_image(), "x");
  EXPECT_EQ(uncached.runs(), 2);
  EXPECT_EQ(uncached.cache_hits(), 0);
}

TEST(CheckPolicy, RejectsBadCommands) {
  EXPECT_THROW(CommandPolicy(command({})), UsageError);
  PolicyCommand jpeg = command({"cat"});
  jpeg.format = io::Format::jpeg;
  EXPECT_THROW(CommandPolicy{jpeg}, UsageError);
  for (double t : {0.0, -1.0, 1e9, std::numeric_limits<double>::quiet_NaN()}) {
    PolicyCommand c = command({"cat"});
    c.timeout_seconds = t;
    EXPECT_THROW(CommandPolicy{c}, UsageError) << t;
  }
}

TEST(CheckPolicy, AnImageTheFormatCannotHoldIsTrouble) {
  PolicyCommand c = command({"cat"});
  c.format = io::Format::pnm;
  CommandPolicy policy(c);
  const cv::Mat rgba(3, 3, CV_8UC4, cv::Scalar::all(1));
  const std::string message = error_of([&] { policy.act(rgba, "'a.png' as given"); });
  EXPECT_TRUE(policy_has(message, "cannot give the policy 'a.png' as given as pnm")) << message;
}

}  // namespace
}  // namespace eq::check
