#pragma once
// The one-line messages the plug-ins hand back in a DnnMessage (dnn_abi.hpp): the libraries'
// own messages span lines (OpenCV's end with a newline, libtorch's carry a C++ stack trace and
// the TorchScript source around the failing call), a tool's diagnostic is one line.

#include <cstdio>
#include <string>

#include "eq/plugin/dnn_abi.hpp"

namespace eq::plugin {

// `text` up to its first line that starts a stack trace or a source excerpt (`stop_at`, when
// given), with runs of white space made one space, cut to fit `message`.
inline void set_message(DnnMessage* message, const std::string& text,
                        const char* stop_at = nullptr) {
  std::string kept = text;
  if (stop_at != nullptr) {
    const auto cut = kept.find(stop_at);
    if (cut != std::string::npos && cut > 0) {
      kept.resize(cut);
    }
  }
  std::string line;
  for (const char c : kept) {
    const bool space = c == '\n' || c == '\r' || c == '\t' || c == ' ';
    if (space && (line.empty() || line.back() == ' ')) {
      continue;
    }
    line += space ? ' ' : c;
  }
  while (!line.empty() && line.back() == ' ') {
    line.pop_back();
  }
  std::snprintf(message->text, sizeof message->text, "%s", line.c_str());
}

}  // namespace eq::plugin
