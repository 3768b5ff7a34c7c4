#pragma once
// A file that appears whole or not at all (after ccache's core::AtomicFile).
//
// The data goes to a temporary file `<folder>/.<name>.tmp.XXXXXX`, made by mkstemp in the
// target's folder (so that the final rename stays on one file system). commit() closes it and
// renames it over the target. The destructor removes the temporary file when commit() was not
// called or failed; it never commits, so that an error half-way leaves no half-written file.
// The new file gets the mode of the file it replaces, or 0666 minus the umask. Not thread-safe.
//
// Whole-or-nothing holds against a process that is killed or fails at any point. Against a
// power failure or a kernel crash it holds only with `sync`: commit() then flushes the data to
// disk (fsync) before the rename, so that a name never survives with its data lost, and files
// committed one after another reach the disk in that order. The flush costs about 0.6 ms per
// file here and serialises writers on the file system's journal, so it is asked for
// (eq-canon --fsync), not the default; the rename alone is what cp, rsync and tar give.

#include <string>
#include <string_view>

namespace eq::io {

class AtomicFile {
 public:
  // Creates the temporary file for `path`. When `overwrite` is false and `path` exists, throws
  // eq::Error naming it; commit() then also refuses to replace a file that appeared meanwhile.
  // With `sync`, commit() flushes the data to disk before the rename (see above). Throws
  // eq::Error when the temporary file cannot be created.
  explicit AtomicFile(const std::string& path, bool overwrite = true, bool sync = false);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Appends `data`; throws eq::Error naming the target when the write fails.
  void write(std::string_view data);
  // Syncs (with `sync`), closes and renames the file into place; throws eq::Error naming the target
  // on failure (the target is then unchanged). Calling it twice is an error.
  void commit();

  const std::string& path() const { return m_path; }
  const std::string& temporary_path() const { return m_temporary_path; }

 private:
  std::string m_path;
  std::string m_temporary_path;
  bool m_overwrite;
  bool m_sync;
  int m_fd = -1;
  bool m_committed = false;
};

}  // namespace eq::io
