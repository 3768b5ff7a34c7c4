#pragma once
// The JSON type of the action layer.
//
// Actions pass through with their key order intact (conventions section 6: unknown fields pass
// through untouched, in input order), so the whole action layer uses nlohmann::ordered_json:
// actions, schemas and the documents it reads. Transform records stay nlohmann::json
// (record.hpp); nlohmann converts between the two implicitly.

#include <nlohmann/json.hpp>
#include <string>

namespace eq::action {

using Json = nlohmann::ordered_json;

// A value as it reads in a message: compact JSON, cut to about 60 characters.
std::string show(const Json& value);

// Parses one JSON document. Throws eq::Error "SOURCE is not valid JSON: parse error at ...".
Json parse_document(const std::string& text, const std::string& source);

// The document as one compact line (no newline), invalid UTF-8 replaced.
std::string dump_line(const Json& value);

}  // namespace eq::action
