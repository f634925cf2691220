#pragma once
// Output that appears complete or not at all: files are written into a staging folder
// beside the target and the folder is renamed onto the target when everything is written.
// A staging folder left by a killed process is named "<target>.partial-<pid>".

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace sim {

/// Failure to write output; the message names the path.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class StagedDirectory {
 public:
  /// Prepare a staging folder for `target`. If `target` exists and `overwrite` is false,
  /// throws OutputError (nothing is touched).
  StagedDirectory(const std::string& target, bool overwrite);
  /// Removes the staging folder unless commit() succeeded.
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  /// Path of a file inside the staging folder.
  std::string file(const std::string& name) const;
  /// Move the staging folder onto the target (replacing an old target when allowed).
  void commit();

  const std::string& target() const { return target_; }

 private:
  std::string target_;
  std::string staging_;
  bool overwrite_;
  bool committed_ = false;
};

/// A text file written line by line inside a staging folder; close() reports a failed write.
class TextFile {
 public:
  /// Opens `path` for writing; throws OutputError naming it when that fails.
  explicit TextFile(const std::string& path);
  ~TextFile();
  TextFile(const TextFile&) = delete;
  TextFile& operator=(const TextFile&) = delete;

  /// printf-style formatted output (C locale).
  void printf(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  /// The text and a newline.
  void line(const std::string& text);
  /// Flush and close; throws OutputError naming the file if anything failed.
  void close();

 private:
  std::string path_;
  std::FILE* f_;
};

/// Write a whole text file atomically: to "<path>.tmp" and rename.
void writeFileAtomic(const std::string& path, const std::string& contents);

/// One data row of a CSV file our writers wrote: its line number (1 is the header) and cells.
struct CsvRow {
  int line = 0;
  std::vector<std::string> cells;
};

/// The data rows of a comma-separated file with a header line (skipped) and `columns` cells
/// per row (no quoting: our files never need it); empty lines are skipped. Throws
/// std::runtime_error "path:line: ..." for a missing file, a missing header (naming `what`)
/// or a row with another number of cells.
std::vector<CsvRow> readCsvRows(const std::string& path, std::size_t columns, const std::string& what);

}  // namespace sim
