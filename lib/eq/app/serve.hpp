#pragma once
// eq-serve (eq-serve(1)): an equivariant proxy between an unchanged client and an unchanged
// policy server (serve/serve_tool.hpp). This source is compiled into eq-serve alone, the one
// binary that links the HTTP, websocket and msgpack libraries.

namespace eq::app {

// The eq-serve command: parses argv and runs (app/run_tool.hpp).
int serve_main(int argc, char** argv);

}  // namespace eq::app
