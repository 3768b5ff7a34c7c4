// Replays the regression inputs of tests/fixtures/regress/TARGET/ through the fuzz targets'
// own bodies (tests/fuzz/fuzz_targets.hpp), and the committed seed corpus too: every input
// must end in a clean refusal (eq::Error) or a result that keeps the target's invariants.
// A finding that comes back aborts the test (and names the input first).

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../fuzz/fuzz_targets.hpp"
#include "test_support.hpp"

namespace eq {
namespace {

using Target = int (*)(const std::uint8_t*, std::size_t);

// Every file under tests/fixtures/regress/TARGET and tests/fuzz/corpus/TARGET.
std::vector<std::filesystem::path> inputs_of(const std::string& target) {
  std::vector<std::filesystem::path> files;
  for (const char* folder : {"/tests/fixtures/regress/", "/tests/fuzz/corpus/"}) {
    const std::filesystem::path dir = test::source_dir() + folder + target;
    if (!std::filesystem::is_directory(dir)) {
      continue;
    }
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.is_regular_file()) {
        files.push_back(entry.path());
      }
    }
  }
  return files;
}

std::size_t replay(const std::string& target, Target run) {
  const auto files = inputs_of(target);
  for (const auto& file : files) {
    std::ifstream in(file, std::ios::binary);
    const std::string bytes(std::istreambuf_iterator<char>(in), {});
    std::fprintf(stderr, "replaying %s\n", file.c_str());
    EXPECT_NO_THROW(run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size())) << file;
  }
  return files.size();
}

TEST(HostileRegress, FrameReader) {
  EXPECT_GT(replay("fuzz_frame_reader", fuzz::fuzz_frame_reader), 20u);
}
TEST(HostileRegress, DecodeImage) {
  EXPECT_GT(replay("fuzz_decode_image", fuzz::fuzz_decode_image), 20u);
}
TEST(HostileRegress, Record) {
  EXPECT_GT(replay("fuzz_record", fuzz::fuzz_record), 2u);
}
TEST(HostileRegress, ActionSchema) {
  EXPECT_GT(replay("fuzz_action_schema", fuzz::fuzz_action_schema), 2u);
}
TEST(HostileRegress, JsonLines) {
  EXPECT_GT(replay("fuzz_json_lines", fuzz::fuzz_json_lines), 3u);
}

}  // namespace
}  // namespace eq
