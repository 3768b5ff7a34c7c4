#include "eq/diagnostics.hpp"

#include <algorithm>
#include <cstdio>

#include "eq/error.hpp"

namespace eq {
namespace {

std::string g_program_name = "eq";

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

const std::string& program_name() {
  return g_program_name;
}

void set_program_name(const std::string& name) {
  g_program_name = name;
}

void warn(const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", g_program_name.c_str(), message.c_str());
}

std::string did_you_mean(const std::string& given, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_distance = 3;  // suggest only near misses
  for (const auto& name : known) {
    std::size_t d = edit_distance(given, name);
    if (d < best_distance) {
      best_distance = d;
      best = name;
    }
  }
  return best.empty() ? "" : " (did you mean " + quote(best) + "?)";
}

}  // namespace eq
