// eq_floor: the decode-plus-encode floor of a frame stream, for bench/run.sh.
//
// Reads a frame stream exactly as eq-canon does (FrameReader) and writes every frame, encoded
// again in its own format (FrameWriter), on stdout: everything eq-canon does except the orbit,
// the scores and the choice. eq-canon's rate divided by this one is the share of the time the
// canonicalization itself costs. Usage: eq_floor [STREAM]
#include <cstdio>

#include "eq/app/run_tool.hpp"
#include "eq/io/frame_reader.hpp"
#include "eq/io/frame_writer.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Decode and re-encode a frame stream (the floor of eq-canon's cost).", "eq_floor"};
  std::string input = "-";
  app.add_option("IMAGE", input, "frame stream (- for stdin)");
  return eq::app::run_tool(app, argc, argv, [&] {
    eq::io::FrameReader reader(input);
    eq::io::FrameWriter writer(stdout);
    std::string encoded;
    while (auto frame = reader.next()) {
      const eq::io::Format format = eq::io::output_format(frame->format, frame->image);
      eq::io::encode(frame->image, {format}, encoded);
      writer.write_encoded(encoded);
    }
    return 0;
  });
}
