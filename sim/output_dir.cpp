#include "sim/output_dir.hpp"

#include <unistd.h>

#include <cstdarg>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace sim {

StagedDirectory::StagedDirectory(const std::string& target, bool overwrite)
    : target_(fs::path(target).lexically_normal().string()), overwrite_(overwrite) {
  if (!target_.empty() && target_.back() == '/') target_.pop_back();
  std::error_code ec;
  if (fs::exists(target_, ec) && !overwrite_)
    throw OutputError(target_ + ": output folder exists already (choose another --out or pass --force)");
  if (fs::exists(target_, ec) && !fs::is_directory(target_, ec))
    throw OutputError(target_ + ": exists and is not a folder");
  const fs::path parent = fs::path(target_).parent_path();
  if (!parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec) throw OutputError(parent.string() + ": cannot create folder: " + ec.message());
  }
  staging_ = target_ + ".partial-" + std::to_string(::getpid());
  fs::remove_all(staging_, ec);
  fs::create_directory(staging_, ec);
  if (ec) throw OutputError(staging_ + ": cannot create folder: " + ec.message());
}

StagedDirectory::~StagedDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

std::string StagedDirectory::file(const std::string& name) const { return (fs::path(staging_) / name).string(); }

void StagedDirectory::commit() {
  std::error_code ec;
  std::string old;
  if (fs::exists(target_, ec)) {
    if (!overwrite_) throw OutputError(target_ + ": output folder appeared while writing");
    old = target_ + ".old-" + std::to_string(::getpid());
    fs::rename(target_, old, ec);
    if (ec) throw OutputError(target_ + ": cannot move the old output aside: " + ec.message());
  }
  fs::rename(staging_, target_, ec);
  if (ec) throw OutputError(target_ + ": cannot rename " + staging_ + " onto it: " + ec.message());
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

TextFile::TextFile(const std::string& path) : path_(path), f_(std::fopen(path.c_str(), "w")) {
  if (!f_) throw OutputError(path + ": cannot open for writing");
}

TextFile::~TextFile() {
  if (f_) std::fclose(f_);
}

void TextFile::printf(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  std::vfprintf(f_, fmt, args);
  va_end(args);
}

void TextFile::line(const std::string& text) {
  std::fputs(text.c_str(), f_);
  std::fputc('\n', f_);
}

void TextFile::close() {
  const bool bad = std::ferror(f_) != 0;
  const int rc = std::fclose(f_);
  f_ = nullptr;
  if (bad || rc != 0) throw OutputError(path_ + ": write failed");
}

void writeFileAtomic(const std::string& path, const std::string& contents) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw OutputError(tmp + ": cannot open for writing");
    out << contents;
    out.flush();
    if (!out) throw OutputError(tmp + ": write failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw OutputError(path + ": cannot rename the written file into place");
  }
}

std::vector<CsvRow> readCsvRows(const std::string& path, std::size_t columns, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ":1: empty file, expected the " + what + " header");
  std::vector<CsvRow> rows;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    CsvRow r;
    r.line = lineno;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) r.cells.push_back(cell);
    if (r.cells.size() != columns)
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": expected " + std::to_string(columns) +
                               " columns, got " + std::to_string(r.cells.size()));
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace sim
