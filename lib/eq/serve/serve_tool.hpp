#pragma once
// eq-serve's options (declared by app/serve.cpp) and its run: which protocol, where to listen,
// where the server is, where the images are in a request, how to canonicalize (eq-canon's orbit
// and scorer options) and how to map actions back (eq-uncanon's --preset, -s, -f, --bounds).
// man eq-serve(1).

#include <string>
#include <vector>

#include "eq/action/uncanon.hpp"
#include "eq/tool_options.hpp"

namespace eq::serve {

struct ServeOptions {
  std::string protocol;  // openvla, openvla-oft, openpi
  std::string upstream;
  std::string host = "127.0.0.1";
  int port = -1;          // -1: the protocol's (8000 openvla and openpi, 8777 openvla-oft)
  std::string image_key;  // a member path (member_path.hpp); empty: the protocol's
  std::vector<std::string> turn_keys;
  std::string instruction_key;  // empty: the protocol's
  std::string layout = "auto";  // auto, hwc, chw
  std::string log_dir;
  double upstream_timeout = 30;
  double upstream_wait = 600;  // openpi: how long to keep trying a server that is not up
  int threads = 4;
  long long max_request_bytes = 64ll << 20;
  OrbitOptions orbit;
  ScorerOptions scoring;
  action::UncanonOptions actions;
};

// Validates, binds, prints the listening line on stderr, serves until SIGINT or SIGTERM, then
// closes the log. Returns the exit status; throws eq::UsageError / eq::Error before serving.
int run_serve(const ServeOptions& options);

}  // namespace eq::serve
