/// @file
/// Files that survive a crash of the writer: whole files replaced only by complete new ones, and
/// journals that only ever grow by whole lines (sweep journals, the CLI's result files).
#pragma once

#include <string>

namespace reldyn {

/// Writes `text` to `path` through a temporary file in the same folder (named for this process,
/// so that processes writing the same file do not collide), fsync'ed and renamed into place.
/// Throws reldyn::Error "cannot write 'PATH': <reason>".
void write_atomically(const std::string& path, const std::string& text);

/// A file opened for appending; each append() is one write(2) of a whole line, then fsync.
class AppendFile {
 public:
  explicit AppendFile(const std::string& path);  ///< throws reldyn::Error
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  void append(const std::string& line);  ///< `line` ends in '\n'; throws reldyn::Error

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace reldyn
