#include "eq/frame_echo.hpp"

#include "eq/error.hpp"

namespace eq {
namespace {

constexpr unsigned long long kMaxEcho = 1ull << 62;

}  // namespace

std::optional<long long> take_frame_echo(nlohmann::ordered_json& answer, const std::string& where) {
  if (!answer.is_object()) {
    return std::nullopt;
  }
  const auto found = answer.find(kFrameEchoKey);
  if (found == answer.end()) {
    return std::nullopt;
  }
  const nlohmann::ordered_json& value = *found;
  const bool number = value.is_number_unsigned() ? value.get<unsigned long long>() >= 1 &&
                                                       value.get<unsigned long long>() <= kMaxEcho
                      : value.is_number_integer() ? value.get<long long>() >= 1
                                                  : false;
  if (!number) {
    std::string text = value.dump();
    if (text.size() > 40) {
      text = text.substr(0, 40) + "...";
    }
    throw Error(where + ": \"" + kFrameEchoKey +
                "\" must be a frame number (an integer >= 1), not " + text);
  }
  const long long echo = value.get<long long>();
  answer.erase(found);
  return echo;
}

void check_frame_echo(long long echo, long long due, const std::string& where,
                      const std::string& who) {
  const std::string said = "\"" + std::string(kFrameEchoKey) + "\": " + std::to_string(echo);
  if (echo < due) {
    throw Error(where + ": a second answer for frame " + std::to_string(echo) + " (" + said +
                ", when frame " + std::to_string(due) + " was due): " + who +
                " printed more than one line for frame " + std::to_string(echo));
  }
  if (echo > due) {
    throw Error(where + ": frame " + std::to_string(due) +
                " got no answer: this line answers frame " + std::to_string(echo) + " (" + said +
                "): " + who + " printed no line for frame " + std::to_string(due));
  }
}

}  // namespace eq
