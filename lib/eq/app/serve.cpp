#include "eq/app/serve.hpp"

#include "eq/app/run_tool.hpp"
#include "eq/app/shared_options.hpp"
#include "eq/serve/serve_tool.hpp"
#include "eq/serve/shutdown_signals.hpp"

namespace eq::app {
namespace {

void add_serve_options(CLI::App& app, serve::ServeOptions& o) {
  app.add_option("-p,--protocol", o.protocol,
                 "the server's protocol: openvla, openvla-oft or openpi")
      ->required()
      ->type_name("NAME");
  app.add_option("-u,--upstream", o.upstream,
                 "the policy server: http://HOST:PORT or https:// (openpi: ws://HOST:PORT[/PATH] "
                 "or wss://)")
      ->required()
      ->type_name("URL");
  app.add_option("--host", o.host, "the address to listen on (default 127.0.0.1: this host only)")
      ->type_name("ADDR");
  app.add_option("--port", o.port,
                 "the port to listen on (default: the protocol's, 8000 or 8777; 0: any free port)")
      ->type_name("PORT");
  app.add_option("--image", o.image_key,
                 "the request member holding the canonicalizing camera image: a key, or a JSON "
                 "Pointer /images/cam_high (default: image, full_image, observation/image)")
      ->type_name("PATH");
  app.add_option("--turn", o.turn_keys,
                 "another image member turned by the same transform, a key or a JSON Pointer "
                 "(repeatable; the others, wrist cameras too, pass unchanged)")
      ->type_name("PATH")
      ->allow_extra_args(false);
  app.add_option("--layout", o.layout,
                 "how image arrays hold their pixels: auto (H x W x C or C x H x W, told apart by "
                 "the channel axis), hwc or chw (default auto)")
      ->type_name("LAYOUT");
  app.add_option("--instruction-key", o.instruction_key,
                 "the request member logged as the instruction (default: instruction, prompt)")
      ->type_name("PATH");
  app.add_option("--log", o.log_dir, "write every step into DIR for eq-check runs")
      ->type_name("DIR");
  app.add_option("--upstream-timeout", o.upstream_timeout,
                 "seconds to wait for the server to connect, and to answer (default 30)")
      ->type_name("SECONDS");
  app.add_option("--upstream-wait", o.upstream_wait,
                 "openpi: seconds to keep trying a server that refuses connections (still "
                 "loading) while its client waits for the metadata (default 600)")
      ->type_name("SECONDS");
  app.add_option("--threads", o.threads, "requests served at once (default 4)")->type_name("N");
  app.add_option("--max-request-bytes", o.max_request_bytes,
                 "refuse larger requests: an HTTP body however framed, a websocket message "
                 "(default 67108864)")
      ->type_name("N");
  add_orbit_options(app, o.orbit);
  add_scorer_options(app, o.scoring);
  add_action_field_options(app, o.actions.schema, o.actions.fields, "the action");
  add_schema_options(app, o.actions.world);
}

}  // namespace

int serve_main(int argc, char** argv) {
  // Before any thread starts, so that every thread inherits the mask (shutdown_signals.hpp).
  serve::block_shutdown_signals();
  CLI::App app{
      "Serve a policy server's protocol equivariantly: canonicalize each request's camera image, "
      "forward it to the server, and map the answered action back.",
      "eq-serve"};
  serve::ServeOptions options;
  add_serve_options(app, options);
  app.footer(
      "Protocols: openvla (POST /act, port 8000), openvla-oft (POST /act, port 8777), "
      "openpi (websocket, port 8000).\n"
      "LeRobot's async inference (gRPC, pickles) is not proxied: see eq-serve(1), NOTES.\n"
      "See eq-serve(1) and eq(7).");
  return run_tool(app, argc, argv, [&] {
    if (options.scoring.list)
      return (ScorerOptions::print_list(), 0);
    return serve::run_serve(options);
  });
}

}  // namespace eq::app
