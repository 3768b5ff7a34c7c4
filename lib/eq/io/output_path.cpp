#include "eq/io/output_path.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

#include "eq/error.hpp"
#include "eq/io/atomic_file.hpp"

namespace eq::io {
namespace {

std::vector<std::string> split(const std::string& name) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t slash = std::min(name.find('/', start), name.size());
    const std::string part = name.substr(start, slash - start);
    if (!part.empty() && part != ".")
      parts.push_back(part);
    start = slash + 1;
  }
  return parts;
}

}  // namespace

OutputFolder::OutputFolder(std::string dir, bool overwrite, bool sync)
    : m_dir(std::move(dir)), m_overwrite(overwrite), m_sync(sync) {
  struct stat info;
  if (m_dir.empty() || ::stat(m_dir.c_str(), &info) != 0 || !S_ISDIR(info.st_mode)) {
    throw Error("the output folder " + quote(m_dir) + " does not exist");
  }
  while (m_dir.size() > 1 && m_dir.back() == '/')
    m_dir.pop_back();
}

std::string OutputFolder::checked(const std::string& name) const {
  const std::string refused = "refusing the output name " + quote(name) + ": ";
  if (name.empty())
    throw Error("refusing an empty output name");
  if (name.find('\0') != std::string::npos) {
    std::string shown;  // a message is a C string: the NUL is shown, not cut at
    for (char c : name)
      shown += c == '\0' ? std::string("\\0") : std::string(1, c);
    throw Error("refusing the output name " + quote(shown) + ": it holds a NUL byte");
  }
  if (name.front() == '/')
    throw Error(refused + "it is an absolute path, which would leave " + quote(m_dir));
  const std::vector<std::string> parts = split(name);
  if (parts.empty())
    throw Error(refused + "it names the output folder itself");
  std::string relative;
  for (const auto& part : parts) {
    if (part == "..")
      throw Error(refused + "a '..' in it would leave " + quote(m_dir));
    relative += (relative.empty() ? "" : "/") + part;
  }
  return relative;
}

std::string OutputFolder::prepare(const std::string& name, bool allow_overwrite) const {
  const std::string relative = checked(name);
  const std::vector<std::string> parts = split(relative);
  std::string path = m_dir;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    path += "/" + parts[i];
    const bool last = i + 1 == parts.size();
    struct stat info;
    if (::lstat(path.c_str(), &info) != 0) {
      if (errno != ENOENT)
        throw Error("cannot check " + quote(path) + ": " + std::strerror(errno));
      if (last)
        break;
      if (::mkdir(path.c_str(), 0777) != 0 && errno != EEXIST)
        throw Error("cannot create the folder " + quote(path) + ": " + std::strerror(errno));
      if (::lstat(path.c_str(), &info) != 0 || !S_ISDIR(info.st_mode))
        throw Error("cannot create the folder " + quote(path));
      continue;
    }
    if (S_ISLNK(info.st_mode)) {
      throw Error("refusing the output name " + quote(name) + ": " + quote(path) +
                  " is a symbolic link");
    }
    if (!last && !S_ISDIR(info.st_mode))
      throw Error("refusing the output name " + quote(name) + ": " + quote(path) +
                  " is not a folder");
    if (last) {
      if (S_ISDIR(info.st_mode))
        throw Error("refusing the output name " + quote(name) + ": " + quote(path) +
                    " is a folder");
      if (!m_overwrite && !allow_overwrite) {
        throw Error(quote(path) + " exists already; not overwriting it (--overwrite replaces it)");
      }
    }
  }
  return path;
}

void OutputFolder::write(const std::string& name, std::string_view bytes,
                         bool allow_overwrite) const {
  const bool overwrite = m_overwrite || allow_overwrite;
  AtomicFile file(prepare(name, allow_overwrite), overwrite, m_sync);
  file.write(bytes);
  file.commit();
}

bool OutputFolder::exists(const std::string& name) const {
  const std::string path = m_dir + "/" + checked(name);
  struct stat info;
  return ::lstat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

}  // namespace eq::io
