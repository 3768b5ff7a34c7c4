#pragma once
// Which fields of a record are images, and what their outputs are called (man eq(7), RECORD
// STREAMS).
//
// --image-field POINTER[,interp=MODE] names a field holding an image path, by JSON Pointer
// ("/image", "/obs/height"). The first field decides the transform; every further field is
// turned by that same transform, with its own interpolation for inexact elements (default:
// --interp's), e.g. "/height,interp=nearest" for a height or label map. With no
// --image-field, the one field is "/image".
//
// Output names: an image read from NAME (relative to the records' root) is written as
// DIR/NAME, with the extension of the format it is written in when that differs
// (rgb/0001.jpg -> rgb/0001.png, since JPEG input is written as png).

#include <optional>
#include <string>
#include <vector>

#include "eq/action/json.hpp"
#include "eq/action/pointer.hpp"
#include "eq/io/frame.hpp"
#include "eq/orbit.hpp"

namespace eq::batch {

struct ImageField {
  action::Pointer pointer;
  std::string text;                            // as given, for messages
  std::optional<Interpolation> interpolation;  // none: --interp's
};

// Parses the --image-field arguments ({"/image"} when empty). Throws eq::UsageError naming the
// bad argument (a pointer with a wildcard, an unknown key, a bad mode, one field twice).
std::vector<ImageField> parse_image_fields(const std::vector<std::string>& specs);

// The path string the field holds in `record`; throws eq::Error "the record's /image is ..."
// when it is missing or not a non-empty string.
std::string image_path(const action::Json& record, const ImageField& field);

// The name of an image read from `name` (as the record gives it) relative to `root`: an
// absolute `name` becomes relative to `root` when it lies inside it; otherwise, or for a name
// that leaves the root through "..", throws eq::Error.
std::string relative_name(const std::string& name, const std::string& root);
// The output name of that image written as `format` (see above); throws like relative_name().
std::string output_name(const std::string& name, const std::string& root, io::Format format);

}  // namespace eq::batch
