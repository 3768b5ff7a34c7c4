#pragma once
// Output names under an output folder (-O DIR), made safe (issue 8, item 3).
//
// A batch tool names its outputs after its inputs ("rgb/0001.png" in a record becomes
// DIR/rgb/0001.png). Such names come from data, so an OutputFolder refuses any name that could
// write outside DIR: an absolute path, a ".." component, an empty name or one with a NUL byte,
// and a path through a symbolic link inside DIR (a folder or the file itself); DIR itself may
// be a link. Missing folders inside DIR are created. An existing file is refused unless the
// folder allows overwriting. Files are written whole or not at all (AtomicFile), so a file
// that exists under its name is complete (after a power failure, only when written with sync). Safe
// to use from several threads at once.
//
// Limitation: the checks run before the write, so a symbolic link that another process puts
// in place between the check and the rename is not caught.

#include <string>
#include <string_view>

namespace eq::io {

class OutputFolder {
 public:
  // Throws eq::Error naming `dir` unless it is an existing folder. With `sync` every file is
  // flushed to disk before it is renamed into place (AtomicFile's `sync`).
  OutputFolder(std::string dir, bool overwrite, bool sync = false);

  // The checked path DIR/NAME, its folders created. Throws eq::Error naming `name` when it is
  // refused (see above), or when it exists and overwriting is off ("... exists already; not
  // overwriting it (--overwrite replaces it)").
  std::string prepare(const std::string& name, bool allow_overwrite = false) const;
  // Writes `bytes` to DIR/NAME atomically, after prepare().
  void write(const std::string& name, std::string_view bytes, bool allow_overwrite = false) const;
  // True when DIR/NAME is an existing regular file (not followed through a link). Throws like
  // prepare() for a refused name.
  bool exists(const std::string& name) const;

  const std::string& dir() const { return m_dir; }

 private:
  // The normalised relative name ("a/./b" -> "a/b"), or throws for a refused one.
  std::string checked(const std::string& name) const;

  std::string m_dir;
  bool m_overwrite;
  bool m_sync;
};

}  // namespace eq::io
