// eq-serve: an equivariant proxy between an unchanged client and an unchanged policy server.
//
// Listens as the policy server would (OpenVLA's or OpenVLA-OFT's POST /act), canonicalizes the
// camera image of each request, forwards the request to the real server, maps the answered
// action back with the step's transform and answers the client in the server's encoding; with
// --log DIR every step is written for eq-check runs. The work is lib/eq/serve/'s
// (serve_tool.hpp); this binary alone links the HTTP library.
#include "eq/cli.hpp"
#include "eq/serve/serve_tool.hpp"
#include "eq/serve/shutdown_signals.hpp"

int main(int argc, char** argv) {
  // Before any thread starts, so that every thread inherits the mask (shutdown_signals.hpp).
  eq::serve::block_shutdown_signals();
  CLI::App app{
      "Serve a policy server's protocol equivariantly: canonicalize each request's camera image, "
      "forward it to the server, and map the answered action back.",
      "eq-serve"};
  eq::serve::ServeOptions options;
  options.add_to(app);
  app.footer(
      "Protocols: openvla (POST /act, port 8000), openvla-oft (POST /act, port 8777), "
      "openpi (websocket, port 8000).\n"
      "See eq-serve(1) and eq(7).");
  return eq::run_tool(app, argc, argv, [&] {
    if (options.scoring.list)
      return (eq::ScorerOptions::print_list(), 0);
    return eq::serve::run_serve(options);
  });
}
