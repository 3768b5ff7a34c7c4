#pragma once
// The frame echo of the stream protocol (man eq(7), The stream protocol).
//
// A policy that reads frames one after another may say which frame each answer is for: the
// member "eq_frame" of its answer object, the 1-based number of the frame it answers counted from
// the first frame it read (examples/closedloop/eqstream.py adds it). Frames reach the policy in
// the order they were sent, so the reader of the answers knows which number is due; with the echo,
// a policy that prints two lines for one frame, or none for another, is named exactly, whatever
// the timing (without it, eq-uncanon can tell only from when lines and records arrive).
// The echo is protocol, not action: the readers take it out before the answer goes on.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace eq {

inline constexpr const char* kFrameEchoKey = "eq_frame";

// Takes "eq_frame" out of `answer` and returns it; nothing when `answer` is not an object or has
// no such member. Throws eq::Error "WHERE: \"eq_frame\" must be a frame number (an integer >= 1),
// not VALUE" for any other value.
std::optional<long long> take_frame_echo(nlohmann::ordered_json& answer, const std::string& where);

// Throws eq::Error when the answer `where` names, which says it answers frame `echo`, arrived when
// frame `due` was due:
//   echo < due: "WHERE: a second answer for frame ECHO (\"eq_frame\": ECHO, when frame DUE was
//               due): WHO printed more than one line for frame ECHO";
//   echo > due: "WHERE: frame DUE got no answer: this line answers frame ECHO (\"eq_frame\":
//               ECHO): WHO printed no line for frame DUE".
// `who` names the policy ("the policy"). Does nothing when echo == due.
void check_frame_echo(long long echo, long long due, const std::string& where,
                      const std::string& who);

}  // namespace eq
