#include "eq/io/imgcodecs_plugin.hpp"

#include "eq/error.hpp"
#include "eq/io/codec.hpp"

namespace eq::io {

ImgcodecsPlugin load_imgcodecs_plugin(const std::vector<std::string>& folders) {
  const PluginLibrary library =
      open_plugin(kImgcodecsPluginName, "imgcodecs", "eq_imgcodecs_abi_version",
                  plugin::kImgcodecsAbiVersion, {"eq_imgcodecs_decode"}, folders);
  ImgcodecsPlugin plugin;
  plugin.path = library.path;
  plugin.problem = library.problem;
  plugin.decode =
      reinterpret_cast<plugin::ImgcodecsDecodeFn>(library.symbol("eq_imgcodecs_decode"));
  return plugin;
}

const ImgcodecsPlugin& imgcodecs_plugin() {
  static const ImgcodecsPlugin plugin = load_imgcodecs_plugin(plugin_search_path());
  return plugin;
}

void decode_other(ByteSpan bytes, cv::Mat& out, const Limits& limits, const std::string& what,
                  const ImgcodecsPlugin& plugin) {
  if (bytes.empty()) {
    throw Error(what + " is empty");
  }
  const ForeignHeader header = probe_foreign(bytes);
  const std::string start = "starts with bytes " + hex_bytes(bytes);
  if (header.width && header.height) {
    check_pixel_limit(*header.width, *header.height, limits, what);
  }
  if (!plugin.loaded()) {
    throw Error("cannot decode " + what + ": not PNG, JPEG or netpbm" +
                (header.kind.empty() ? " (it " + start + ")" : "") + ", and " + plugin.problem);
  }
  plugin::ImgcodecsResult result;
  cv::Mat image;
  plugin.decode(bytes.data(), bytes.size(), limits.max_pixels, &image, &result);
  if (result.status == plugin::kImgcodecsTooLarge) {
    check_pixel_limit(result.width, result.height, limits, what);
  }
  if (result.status != plugin::kImgcodecsDecoded) {
    if (header.kind.empty()) {
      throw Error(what + " is not an image eq-tools can read (" + start + ")");
    }
    throw Error("cannot decode " + what + " (" + header.kind + "): " + result.message);
  }
  check_frame_type(image, what);
  out = image;
}

}  // namespace eq::io
