#include "eq/action/uncanon.hpp"

#include <cerrno>
#include <cstring>
#include <optional>

#include "eq/action/document_reader.hpp"
#include "eq/action/schema.hpp"
#include "eq/action/transform_list.hpp"
#include "eq/error.hpp"

namespace eq::action {
namespace {

void write_line(const Json& action, std::FILE* out) {
  const std::string line = dump_line(action) + "\n";
  // Flushed per line: a policy in a loop waits for each action.
  if (std::fwrite(line.data(), 1, line.size(), out) != line.size() || std::fflush(out) != 0) {
    throw Error(std::string("writing output failed: ") + std::strerror(errno));
  }
}

}  // namespace

void uncanon(const UncanonOptions& options, std::FILE* out) {
  Schema schema;
  if (!options.schema.empty()) {
    schema = Schema::from_argument(options.schema);
  }
  schema.append(Schema::from_shorthands(options.fields));
  if (schema.empty()) {
    throw UsageError("no fields to map: give -s SCHEMA or -f POINTER=TYPE");
  }
  if (options.transform == "-" && options.input == "-") {
    throw UsageError("the transform and the actions cannot both come from standard input");
  }
  // The records are read when the first action arrives, not before: in a one-frame pipeline
  // (eq-canon -t t.json | policy | eq-uncanon -t t.json) eq-canon commits t.json before the
  // policy sees its image, so it exists by the time the policy has answered.
  std::optional<TransformList> transforms;

  DocumentReader actions(options.input, "");
  for (std::size_t n = 0;; ++n) {
    std::optional<Json> action = actions.next();
    if (!action) {
      break;
    }
    if (!transforms) {
      transforms.emplace(TransformList::read(options.transform));
    }
    const TransformRecord& record = transforms->for_action(n, actions.where());
    const Affine2& map = options.inverse ? record.to_canonical : record.from_canonical;
    try {
      write_line(schema.apply(*action, map), out);
    } catch (const Error& e) {
      throw Error(actions.where() + ": " + e.what());
    }
  }
}

}  // namespace eq::action
