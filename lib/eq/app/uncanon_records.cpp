#include "eq/app/uncanon_records.hpp"

#include "eq/action/calibration.hpp"
#include "eq/action/schema.hpp"
#include "eq/batch/record_stream.hpp"
#include "eq/error.hpp"
#include "eq/record.hpp"

namespace eq::app {

int uncanon_records(const action::UncanonOptions& options, const UncanonRecordOptions& records,
                    std::FILE* out) {
  if (!options.transform.empty()) {
    throw UsageError("-t does not apply to --records: each record carries its transform as \"eq\"");
  }
  action::Schema schema;
  if (!options.schema.empty())
    schema = action::Schema::from_argument(options.schema);
  schema.append(action::Schema::from_shorthands(options.fields));
  if (schema.empty())
    throw UsageError("no fields to map: give -s SCHEMA or -f POINTER=TYPE");

  batch::RecordRun run;
  run.input = options.input;
  run.keep_going = records.keep_going;
  run.progress = false;  // a replay stream is fast; its consumer shows progress if anyone does
  return batch::run_records(
      run,
      [&](action::Json& record, int) {
        if (!record.contains("eq"))
          throw Error("the record has no \"eq\" transform record");
        TransformRecord transform;
        try {
          transform = record_from_json(nlohmann::json(record["eq"]));
        } catch (const Error& e) {
          throw Error("its \"eq\": " + std::string(e.what()));
        }
        return action::dump_line(schema.apply(
            record, action::frame_map_for(transform, options.inverse, schema.calibration())));
      },
      out);
}

}  // namespace eq::app
