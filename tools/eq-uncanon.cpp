// eq-uncanon: map a policy's actions from the canonical frame back to the original frame
// (or, with --inverse, demonstrations from the original frame into the canonical one).

#include <string>

#include "eq/action/field_type.hpp"
#include "eq/action/uncanon.hpp"
#include "eq/batch/uncanon_records.hpp"
#include "eq/cli.hpp"
#include "eq/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Map the actions a policy chose on canonical images back to the original frame, with the "
      "transform records eq-canon wrote.",
      "eq-uncanon"};
  eq::action::UncanonOptions options;
  app.add_option("-t,--transform", options.transform,
                 "transform record(s) from eq-canon -t: one JSON object, or JSON Lines with one "
                 "record per action")
      ->type_name("FILE");
  app.add_option("-s,--schema", options.schema, "a schema file or inline JSON ({\"fields\":[...]})")
      ->type_name("SCHEMA");
  app.add_option("-f,--field", options.fields,
                 "a field shorthand, repeatable: -f /pick=pixel_point -f "
                 "'/angle=planar_angle,units=deg'")
      ->type_name("SPEC")
      ->allow_extra_args(false);
  app.add_flag("--inverse", options.inverse,
               "map from the original frame into the canonical frame (demonstrations for "
               "training) instead of back");
  options.world.add_to(app);
  app.add_option("ACTION", options.input,
                 "a JSON action file, or JSON Lines of actions; - or nothing = standard input")
      ->type_name("");

  std::string types;
  for (const auto& type : eq::action::field_types()) {
    types += "\n  " + type.name + std::string(16 - type.name.size(), ' ') + type.summary;
  }
  app.footer("Field types:" + types +
             "\n\nWith no ACTION, or when ACTION is -, read standard input.\n"
             "See eq-uncanon(1) and eq(7).");

  eq::batch::UncanonRecordOptions records;
  records.add_to(app);

  return eq::run_tool(app, argc, argv, [&] {
    if (records.records)
      return eq::batch::uncanon_records(options, records);
    if (options.transform.empty())
      throw eq::UsageError("--transform is required (or --records: records carry their own)");
    eq::action::uncanon(options);
    return 0;
  });
}
