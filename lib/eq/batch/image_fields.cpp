#include "eq/batch/image_fields.hpp"

#include <cctype>
#include <filesystem>

#include "eq/error.hpp"

namespace eq::batch {
namespace {

// The extensions that already name `format` (format_for_path's list).
bool extension_names(const std::string& extension, io::Format format) {
  std::string e;
  for (char c : extension)
    e += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  switch (format) {
    case io::Format::png:
      return e == ".png";
    case io::Format::jpeg:
      return e == ".jpg" || e == ".jpeg";
    case io::Format::pnm:
      return e == ".pnm" || e == ".pgm" || e == ".ppm" || e == ".pbm";
    case io::Format::pam:
      return e == ".pam";
    case io::Format::pfm:
      return e == ".pfm";
    case io::Format::other:
      return false;
  }
  return false;
}

}  // namespace

std::vector<ImageField> parse_image_fields(const std::vector<std::string>& specs) {
  std::vector<ImageField> fields;
  for (const std::string& spec : specs.empty() ? std::vector<std::string>{"/image"} : specs) {
    ImageField field;
    field.text = spec;
    const std::size_t comma = spec.find(',');
    try {
      field.pointer = action::Pointer::parse(spec.substr(0, comma));
    } catch (const Error& e) {
      throw UsageError("--image-field " + quote(spec) + ": " + e.what());
    }
    if (field.pointer.has_wildcard() || field.pointer.tokens().empty()) {
      throw UsageError("--image-field " + quote(spec) +
                       " must name one field of the record, without wildcards");
    }
    if (comma != std::string::npos) {
      const std::string option = spec.substr(comma + 1);
      if (option.rfind("interp=", 0) != 0) {
        throw UsageError("--image-field " + quote(spec) + ": unknown option " + quote(option) +
                         " (expected interp=bilinear or interp=nearest)");
      }
      field.interpolation = parse_interpolation(option.substr(7));
    }
    for (const auto& other : fields) {
      if (other.pointer == field.pointer)
        throw UsageError("--image-field " + quote(spec) + " is given twice");
    }
    fields.push_back(std::move(field));
  }
  return fields;
}

std::string image_path(const action::Json& record, const ImageField& field) {
  const std::string what = "the record's " + field.pointer.to_string();
  const action::Json& value = field.pointer.get(record, "the record");
  if (!value.is_string() || value.get_ref<const std::string&>().empty())
    throw Error(what + " is not an image path but " + action::show(value));
  // A NUL would cut the name where the system reads it, and the rest would still count here.
  if (value.get_ref<const std::string&>().find('\0') != std::string::npos)
    throw Error(what + " holds a NUL byte: " + action::show(value));
  return value.get<std::string>();
}

std::string relative_name(const std::string& name, const std::string& root) {
  namespace fs = std::filesystem;
  fs::path relative = fs::path(name).lexically_normal();
  if (relative.is_absolute()) {
    fs::path base = fs::absolute(root).lexically_normal();
    if (base.filename().empty())
      base = base.parent_path();  // a trailing slash
    relative = relative.lexically_relative(base);
    if (relative.empty() || *relative.begin() == "..") {
      throw Error("the image " + quote(name) + " is outside the root " + quote(root) +
                  ", so it has no name under the output folder");
    }
  } else if (!relative.empty() && *relative.begin() == "..") {
    throw Error("the image " + quote(name) + " leaves the root " + quote(root) +
                ", so it has no name under the output folder");
  }
  return relative.string();
}

std::string output_name(const std::string& name, const std::string& root, io::Format format) {
  std::filesystem::path relative = relative_name(name, root);
  if (!extension_names(relative.extension().string(), format))
    relative.replace_extension(format == io::Format::jpeg ? "jpg" : io::to_string(format));
  return relative.string();
}

}  // namespace eq::batch
