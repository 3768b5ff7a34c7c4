// eq-serve: an equivariant proxy between an unchanged client and an unchanged policy server.
//
// Listens as the policy server would (OpenVLA's or OpenVLA-OFT's POST /act, openpi's
// websocket), canonicalizes the camera image of each request, forwards the request to the real
// server, maps the answered action back with the step's transform and answers the client in the
// server's encoding; with --log DIR every step is written for eq-check runs. The work is
// lib/eq/app/serve.hpp's and lib/eq/serve/'s.
#include "eq/app/serve.hpp"

int main(int argc, char** argv) {
  return eq::app::serve_main(argc, argv);
}
