#pragma once
// The environment's end of a persistent policy: a command started once that reads one frame on
// its standard input and answers one JSON line (eq(7), "The stream protocol"), restarted after
// a fault.
//
// Raw: the command itself (a policy, or a client of a policy server such as openpi_client.py).
// Wrapped: the closed loop of eq(7),
//     eq-canon CANON... -o png -t FIFO | COMMAND | eq-uncanon -t FIFO -s SCHEMA
// with the environment in the middle of both streams, so that every step can be logged as
// eq-check runs reads it: `eq-canon -t REC1 | COMMAND` runs as one process group (bash, which
// then lets go of both ends, so that a policy that dies closes the stream at once), and
// eq-uncanon -t REC2 as another. For each frame the environment reads the policy's line and
// the record eq-canon wrote into REC1 before the frame left (so it is there when the policy has
// answered), writes the record into REC2 and then the line into eq-uncanon: eq-uncanon always
// has record n when action n comes (a tee in either stream could lag behind the action and
// trip eq-uncanon's check that the streams are in step). The bytes pass unchanged.
//
// A fault (no answer within the timeout, a command that dies, closes a stream or prints more
// lines than frames; eq::process::StreamProcess says which) is an exception from step() or
// map_back(): the process groups are killed then, and the next step() starts them again.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "eq/process/stream_process.hpp"

namespace sim {

struct LinkOptions {
  std::vector<std::string> command;  // the policy (argv)
  double timeout_seconds = 30;       // per step, the first after a start included
  // Wrapped when canon is set: eq-canon's options (orbit and scorer), the schema for
  // eq-uncanon, and where the two tools are.
  std::optional<std::vector<std::string>> canon;
  std::string schema;
  std::string eq_canon = "eq-canon", eq_uncanon = "eq-uncanon";
  std::string fifo_dir;  // an empty folder of the environment's for the FIFOs
};

// One step's exchange. Raw: `answer` is the action to execute. Wrapped: `answer` is the policy's
// action in the canonical frame and `record` eq-canon's transform record; map_back() gives the
// executed action.
struct Exchange {
  std::string answer;
  std::string record;
};

class PolicyLink {
 public:
  explicit PolicyLink(LinkOptions options);
  ~PolicyLink();
  PolicyLink(const PolicyLink&) = delete;
  PolicyLink& operator=(const PolicyLink&) = delete;

  // Sends one frame (the bytes of a PNG) and returns the answer. Throws eq::Error on a fault,
  // after which the processes are gone (restarted by the next call). `context` names the step.
  Exchange step(const std::string& frame, const std::string& context);
  // Wrapped: the executed action, the canonical answer mapped back by eq-uncanon with its
  // record.
  std::string map_back(const Exchange& exchange, const std::string& context);
  // Wrapped: the step's answer is not sent on (it is not an action). The processes are
  // restarted at the next step, so that the policy's frames and eq-uncanon's actions (and a
  // frame number the policy echoes, eq(7)) start again together.
  void drop(const Exchange& exchange);
  // Closes the command's input and waits for it to end cleanly. Throws eq::Error.
  void finish();
  // Starts so far (1 after the first step, one more per restart).
  int starts() const { return m_starts; }
  bool wrapped() const { return m_options.canon.has_value(); }

 private:
  void start();
  void stop();
  std::string read_record(const std::string& context);

  LinkOptions m_options;
  std::unique_ptr<eq::process::StreamProcess> m_process;  // the policy (wrapped: eq-canon | it)
  std::unique_ptr<eq::process::StreamProcess> m_uncanon;  // wrapped: eq-uncanon
  int m_records_in = -1, m_records_out = -1;              // wrapped: REC1, REC2
  std::string m_records_pending;
  int m_starts = 0;
};

}  // namespace sim
