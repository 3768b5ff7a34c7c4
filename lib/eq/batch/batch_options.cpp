#include "eq/batch/batch_options.hpp"

#include "eq/batch/ordered_pool.hpp"
#include "eq/error.hpp"

namespace eq::batch {
namespace {

// The record-only options, by the name CLI11 counts them under.
const std::vector<std::string> kRecordOnly = {"--image-field", "--root",      "--keep-going",
                                              "--out-dir",     "--overwrite", "--resume",
                                              "--fsync",       "--schema",    "--field"};

}  // namespace

void BatchOptions::add_to(CLI::App& app) {
  app.add_option("-j,--jobs", jobs, "worker threads (0 = one per core)")->capture_default_str();
  app.add_flag("--records", records, "the input is a record stream (JSON Lines) naming images");
  app.add_option("--image-field", image_fields,
                 "a record field holding an image path, POINTER[,interp=MODE] (repeatable; "
                 "default /image; the first decides the transform)")
      ->type_name("FIELD")
      ->allow_extra_args(false);
  app.add_option("--root", root,
                 "take relative image paths against DIR (default: the record file's folder)")
      ->type_name("DIR");
  app.add_flag("--keep-going", keep_going, "report a bad record, carry on, exit 2 at the end");
  app.add_option("--total", total, "frames to expect, for the progress line")->type_name("N");
}

void BatchOptions::add_output_to(CLI::App& app) {
  app.add_option("-O,--out-dir", out_dir, "write the canonical images of --records under DIR")
      ->type_name("DIR");
  app.add_flag("--overwrite", overwrite, "replace existing output files");
  app.add_flag("--resume", resume, "skip records whose outputs a previous run finished");
  app.add_flag("--fsync", fsync,
               "flush each output file to disk before renaming it into place (survives a "
               "power failure; slower)");
  app.add_option("-s,--schema,--action-schema", schema,
                 "bring the record's action into the canonical frame (schema file or inline "
                 "JSON, pointers into the record)")
      ->type_name("SCHEMA");
  app.add_option("-f,--field", fields,
                 "an action field shorthand, e.g. -f /action/pick=pixel_point")
      ->type_name("SPEC")
      ->allow_extra_args(false);
}

void BatchOptions::validate(const CLI::App& app,
                            const std::vector<std::string>& not_with_records) const {
  worker_count(jobs);
  if (total < 0)
    throw UsageError("--total must be a number of frames >= 0, not " + std::to_string(total));
  if (records) {
    for (const auto& name : not_with_records) {
      if (app.count(name) > 0)
        throw UsageError(name + " does not apply to --records (record streams)");
    }
    return;
  }
  for (const auto& name : kRecordOnly) {
    // Options the tool did not add are not there to count.
    try {
      if (app.count(name) > 0)
        throw UsageError(name + " needs --records (it applies to record streams)");
    } catch (const CLI::OptionNotFound&) {
    }
  }
}

}  // namespace eq::batch
