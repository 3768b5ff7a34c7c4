#include "eq/app/shared_options.hpp"

#include "eq/batch/ordered_pool.hpp"
#include "eq/error.hpp"

namespace eq::app {
namespace {

// The record-only options, by the name CLI11 counts them under.
const std::vector<std::string> kRecordOnly = {
    "--image-field", "--root",  "--keep-going", "--out-dir", "--overwrite",
    "--resume",      "--fsync", "--schema",     "--field",   "--action-schema"};

}  // namespace

void add_orbit_options(CLI::App& app, OrbitOptions& o) {
  app.add_option("-g,--group", o.group, "C<N> or D<N>: the group whose orbit is taken")
      ->capture_default_str()
      ->type_name("GROUP");
  app.add_option("--canvas", o.canvas, "canvas policy: square, keep or diagonal")
      ->capture_default_str()
      ->type_name("POLICY");
  app.add_option("--fill", o.fill, "value of canvas pixels the input does not cover")
      ->capture_default_str()
      ->type_name("VALUE");
  app.add_option("--interp", o.interpolation, "bilinear or nearest, for inexact elements")
      ->capture_default_str()
      ->type_name("MODE");
  app.add_flag("--disk-mask", o.disk_mask,
               "fill everything outside the disk inscribed in the canvas");
  app.add_option("--translate", o.translation,
                 "centre the input on the canvas first: none, mass, foreground or peak")
      ->capture_default_str()
      ->type_name("MODE");
}

void add_scorer_options(CLI::App& app, ScorerOptions& o) {
  app.add_option("-m,--scorer", o.scorer, "the scorer (see --list-scorers)")
      ->capture_default_str()
      ->type_name("SCORER");
  app.add_option("--tie-tolerance", o.tie_tolerance, "scores within this of the best are tied")
      ->capture_default_str()
      ->type_name("T");
  app.add_flag("--list-scorers", o.list, "list the scorers and exit");
  app.add_option("--device", o.device, "where a TorchScript network runs: cpu, cuda or cuda:N")
      ->capture_default_str()
      ->type_name("DEVICE");
  app.add_option("--intra-threads", o.intra_threads,
                 "threads of one forward pass of a TorchScript network (per -j worker)")
      ->capture_default_str()
      ->type_name("N");
  app.add_flag("--no-probe", o.no_probe, "use a network without probing it first");
}

void add_output_options(CLI::App& app, OutputOptions& o) {
  app.add_option("-o,--format", o.format, "output image format: png, jpeg, pnm, pam or pfm")
      ->type_name("FORMAT");
  add_max_pixels_option(app, o.max_pixels);
}

void add_batch_options(CLI::App& app, BatchOptions& o) {
  app.add_option("-j,--jobs", o.jobs, "worker threads (0 = one per core)")
      ->capture_default_str()
      ->type_name("N");
  add_records_option(app, o.records_path,
                     "the input is a record stream (JSON Lines) naming images: FILE, or the "
                     "positional input");
  app.add_option("--image-field", o.image_fields,
                 "a record field holding an image path, POINTER[,interp=MODE] (repeatable; "
                 "default /image; the first decides the transform)")
      ->type_name("FIELD")
      ->allow_extra_args(false);
  app.add_option("--root", o.root,
                 "take relative image paths against DIR (default: the record file's folder)")
      ->type_name("DIR");
  app.add_flag("--keep-going", o.keep_going, "report a bad record, carry on, exit 2 at the end");
  app.add_option("--total", o.total, "frames to expect, for the progress line")->type_name("N");
}

void add_record_output_options(CLI::App& app, BatchOptions& o) {
  app.add_option("-O,--out-dir", o.out_dir, "write the canonical images of --records under DIR")
      ->type_name("DIR");
  app.add_flag("--overwrite", o.overwrite, "replace existing output files");
  app.add_flag("--resume", o.resume, "skip records whose outputs a previous run finished");
  app.add_flag("--fsync", o.fsync,
               "flush each output file to disk before renaming it into place (survives a "
               "power failure; slower)");
  add_action_field_options(app, o.schema, o.fields, "the record");
}

void add_action_field_options(CLI::App& app, std::string& schema, std::vector<std::string>& fields,
                              const std::string& pointers_into) {
  app.add_option("-s,--schema", schema,
                 "the action fields: a schema file or inline JSON ({\"fields\": [...]}), "
                 "pointers into " +
                     pointers_into)
      ->type_name("SCHEMA");
  // One value per -f, so that the inputs after it are not taken for fields.
  app.add_option("-f,--field", fields,
                 "an action field shorthand POINTER=TYPE[,key=value...], repeatable: -f "
                 "/pick=pixel_point -f '/angle=planar_angle,units=deg'")
      ->type_name("SPEC")
      ->allow_extra_args(false);
}

void validate_batch_options(const BatchOptions& o, const CLI::App& app,
                            const std::vector<std::string>& not_with_records) {
  batch::worker_count(o.jobs);
  if (o.total < 0)
    throw UsageError("--total must be a number of frames >= 0, not " + std::to_string(o.total));
  if (o.records) {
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

void add_schema_options(CLI::App& app, action::WorldOptions& o) {
  app.add_option("--preset", o.preset,
                 "the schema of a published policy: cliport, libero, openvla-libero, rt1, pusht, "
                 "rlbench "
                 "(see eq-uncanon(1), PRESETS)")
      ->type_name("NAME");
  app.add_option("--bounds", o.bounds,
                 "per-component bounds (q01/q99) of a normalisation, e.g. OpenVLA-OFT's "
                 "dataset_statistics.json")
      ->type_name("FILE");
  app.add_option("--bounds-key", o.bounds_key, "the data set of --bounds FILE to use")
      ->type_name("KEY");
}

void add_world_options(CLI::App& app, action::WorldOptions& o) {
  add_schema_options(app, o);
  app.add_option("--heightmap", o.heightmap,
                 "a 1-channel height map (metres above z_min) of the frame the actions are "
                 "mapped into, for z=heightmap fields")
      ->type_name("FILE");
  app.add_option("--map-dir", o.map_dir, "write turned map files (map fields) into DIR")
      ->type_name("DIR");
}

CLI::Option* add_max_pixels_option(CLI::App& app, long long& max_pixels) {
  return app.add_option("--max-pixels", max_pixels, "refuse frames of more pixels")
      ->type_name("N")
      ->capture_default_str();
}

CLI::Option* add_records_option(CLI::App& app, std::string& path, const std::string& help) {
  return app.add_option("--records", path, help)->expected(0, 1)->type_name("[FILE]");
}

bool take_records_option(const CLI::Option* records, const std::string& path, const CLI::App& app,
                         const std::string& positional, std::string& input) {
  if (records->count() == 0)
    return false;
  if (!path.empty()) {
    if (app.count(positional) > 0) {
      throw UsageError("the record stream is named twice: --records " + quote(path) + " and " +
                       quote(input));
    }
    input = path;
  }
  return true;
}

void take_batch_records(BatchOptions& o, const CLI::App& app, const std::string& positional,
                        std::string& input) {
  o.records =
      take_records_option(app.get_option("--records"), o.records_path, app, positional, input);
}

CLI::Option* add_overwrite_option(CLI::App& app, bool& overwrite) {
  return app.add_flag("--overwrite", overwrite, "replace existing files under -O DIR");
}

}  // namespace eq::app
