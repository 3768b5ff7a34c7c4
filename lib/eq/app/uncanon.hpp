#pragma once
// eq-uncanon (eq-uncanon(1)): map a policy's actions from the canonical frame back to the
// original frame (or, with --inverse, demonstrations from the original frame into the canonical
// one), with the transform records eq-canon wrote (action/uncanon.hpp), or, with --records, a
// record stream whose records carry their own (app/uncanon_records.hpp).

namespace eq::app {

// The eq-uncanon command: parses argv and runs (app/run_tool.hpp).
int uncanon_main(int argc, char** argv);

}  // namespace eq::app
