// The stream protocol's frame echo (frame_echo.hpp): taken out of an answer object, checked
// against the frame that is due, each mismatch named by its frame.
#include "eq/frame_echo.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace eq {
namespace {

using test::error_of;

TEST(FrameEcho, IsTakenOutOfTheAnswerInItsOrder) {
  auto answer = nlohmann::ordered_json::parse(R"({"pick":[1,2],"eq_frame":7,"angle":0.5})");
  EXPECT_EQ(take_frame_echo(answer, "line 7"), 7);
  EXPECT_EQ(answer.dump(), R"({"pick":[1,2],"angle":0.5})");
  EXPECT_EQ(take_frame_echo(answer, "line 7"), std::nullopt) << "none left";
  auto list = nlohmann::ordered_json::parse(R"([{"eq_frame":1}])");
  EXPECT_EQ(take_frame_echo(list, "line 1"), std::nullopt) << "only an object echoes";
  EXPECT_EQ(list.dump(), R"([{"eq_frame":1}])");
}

TEST(FrameEcho, AnythingButAFrameNumberIsRefused) {
  for (const char* bad : {"0", "-3", "2.5", "\"3\"", "null", "true", "[1]", "1e30"}) {
    auto answer = nlohmann::ordered_json::parse(std::string(R"({"eq_frame":)") + bad + "}");
    EXPECT_EQ(error_of([&] { take_frame_echo(answer, "standard input line 2"); }),
              std::string("standard input line 2: \"eq_frame\" must be a frame number (an "
                          "integer >= 1), not ") +
                  nlohmann::ordered_json::parse(bad).dump())
        << bad;
  }
}

TEST(FrameEcho, ASecondOrAMissingAnswerIsNamedByItsFrame) {
  check_frame_echo(4, 4, "line 4", "the policy");
  EXPECT_EQ(error_of([] { check_frame_echo(3, 4, "standard input line 4", "the policy"); }),
            "standard input line 4: a second answer for frame 3 (\"eq_frame\": 3, when frame 4 "
            "was due): the policy printed more than one line for frame 3");
  EXPECT_EQ(error_of([] { check_frame_echo(4, 3, "standard input line 3", "the policy"); }),
            "standard input line 3: frame 3 got no answer: this line answers frame 4 "
            "(\"eq_frame\": 4): the policy printed no line for frame 3");
}

}  // namespace
}  // namespace eq
