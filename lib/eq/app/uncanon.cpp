#include "eq/app/uncanon.hpp"

#include <string>

#include "eq/action/field_type.hpp"
#include "eq/action/uncanon.hpp"
#include "eq/app/run_tool.hpp"
#include "eq/app/shared_options.hpp"
#include "eq/app/uncanon_records.hpp"
#include "eq/error.hpp"

namespace eq::app {

int uncanon_main(int argc, char** argv) {
  CLI::App app{
      "Map the actions a policy chose on canonical images back to the original frame, with the "
      "transform records eq-canon wrote.",
      "eq-uncanon"};
  action::UncanonOptions options;
  app.add_option("-t,--transform", options.transform,
                 "transform record(s) from eq-canon -t: one JSON object, or JSON Lines with one "
                 "record per action")
      ->type_name("FILE");
  add_action_field_options(app, options.schema, options.fields, "the action");
  app.add_flag("--inverse", options.inverse,
               "map from the original frame into the canonical frame (demonstrations for "
               "training) instead of back");
  add_world_options(app, options.world);
  app.add_option("ACTION", options.input,
                 "a JSON action file, or JSON Lines of actions; - or nothing = standard input")
      ->type_name("");

  std::string types;
  for (const auto& type : action::field_types()) {
    types += "\n  " + type.name + std::string(16 - type.name.size(), ' ') + type.summary;
  }
  app.footer("Field types:" + types +
             "\n\nWith no ACTION, or when ACTION is -, read standard input.\n"
             "See eq-uncanon(1) and eq(7).");

  UncanonRecordOptions records;
  std::string records_path;
  CLI::Option* records_option = add_records_option(
      app, records_path,
      "the input is a record stream whose records carry their transform as \"eq\": FILE, or "
      "ACTION");
  app.add_flag("--keep-going", records.keep_going,
               "with --records: report a bad record, carry on, exit 2 at the end");

  return run_tool(app, argc, argv, [&] {
    records.records =
        take_records_option(records_option, records_path, app, "ACTION", options.input);
    if (records.records)
      return uncanon_records(options, records);
    if (options.transform.empty())
      throw UsageError("--transform is required (or --records: records carry their own)");
    eq::action::uncanon(options);
    return 0;
  });
}

}  // namespace eq::app
