#pragma once
// The options several eq-* tools share, declared on a command line once, so that each is
// spelt, defaulted and documented the same in every tool (man eq(7), "Common options"; the
// values and their validation are in tool_options.hpp, app/batch_options.hpp and
// action/uncanon.hpp). Application layer: only app/ sources include this header.
//
// One flag means one thing everywhere:
//   --records FILE   the input is a record stream, read from FILE (- for standard input);
//                    eq-canon, eq-score and eq-uncanon also take the old flag form, --records
//                    with the stream as the positional input (add_records_option); eq-check
//                    and eq-fit take FILE only
//   -O, --out-dir    a folder the tool writes files into; an existing file there is replaced
//                    only with --overwrite (add_overwrite_option); eq-orbit, which used to
//                    replace silently, still replaces without it but says so once
//   --max-pixels N   refuse frames of more pixels (add_max_pixels_option)

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "eq/action/uncanon.hpp"
#include "eq/app/batch_options.hpp"
#include "eq/tool_options.hpp"

namespace eq::app {

// -g, --canvas, --fill, --interp, --disk-mask, --translate.
void add_orbit_options(CLI::App& app, OrbitOptions& o);
// -m, --tie-tolerance, --list-scorers, --device, --intra-threads, --no-probe.
void add_scorer_options(CLI::App& app, ScorerOptions& o);
// -o and --max-pixels.
void add_output_options(CLI::App& app, OutputOptions& o);
// --max-pixels N.
CLI::Option* add_max_pixels_option(CLI::App& app, long long& max_pixels);
// --overwrite: replace existing files under -O DIR.
CLI::Option* add_overwrite_option(CLI::App& app, bool& overwrite);

// --records [FILE]: the input is a record stream. Given a FILE, the stream is read from it;
// given alone, the stream is the tool's positional input (the spelling of earlier versions,
// which keeps working). Call take_records_option() after parsing.
CLI::Option* add_records_option(CLI::App& app, std::string& path, const std::string& help);
// Whether --records was given; a FILE it named becomes `input` (the value of the positional
// `positional`). Throws eq::UsageError when both name the stream.
bool take_records_option(const CLI::Option* records, const std::string& path, const CLI::App& app,
                         const std::string& positional, std::string& input);

// -j, --records, --image-field, --root, --keep-going and --total. Call
// take_batch_records() after parsing.
void add_batch_options(CLI::App& app, BatchOptions& o);
// Sets o.records, and the input (`positional`) to the file --records named, if any.
void take_batch_records(BatchOptions& o, const CLI::App& app, const std::string& positional,
                        std::string& input);
// -O, --overwrite, --resume, --fsync, -s and -f of eq-canon's record mode.
void add_record_output_options(CLI::App& app, BatchOptions& o);
// Throws eq::UsageError for record options given without --records, and for a bad -j or
// --total. `not_with_records` lists options of the tool itself that make no sense with
// records (given as their names, e.g. "--apply"), checked against `app`.
void validate_batch_options(const BatchOptions& o, const CLI::App& app,
                            const std::vector<std::string>& not_with_records);

// -s, --schema SCHEMA and -f, --field SPEC (repeatable): the action fields of a schema file or
// inline JSON and of field shorthands, their pointers into `pointers_into` ("the record").
void add_action_field_options(CLI::App& app, std::string& schema, std::vector<std::string>& fields,
                              const std::string& pointers_into);

// --preset, --bounds and --bounds-key (the options eq-check shares with eq-uncanon).
void add_schema_options(CLI::App& app, action::WorldOptions& o);
// The schema options, then --heightmap and --map-dir.
void add_world_options(CLI::App& app, action::WorldOptions& o);

}  // namespace eq::app
