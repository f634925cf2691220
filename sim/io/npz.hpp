// A reader of NumPy .npz archives (a zip of .npy arrays, stored or deflated) for the real
// datasets of docs/vislam.md. The .npy header is parsed here; zip is left to libzip. Every
// failure is an NpzError whose message starts with the archive's name and names the member.
// The header's claims (shape, dtype) are checked against the member's uncompressed size
// before anything is allocated by them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace sim {

/// Anything wrong with an archive or one of its arrays: "<file>: member '<m>': <what>".
class NpzError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What the .npy header of a member says.
struct NpyHeader {
  int major = 1;                     ///< format version 1, 2 or 3
  int minor = 0;
  std::string descr;                 ///< dtype as written, e.g. "<f8"
  bool fortran_order = false;        ///< data stored column-major
  std::vector<std::size_t> shape;    ///< () for a scalar
  std::size_t data_offset = 0;       ///< bytes from the member's start to the data
  std::size_t item_size = 0;         ///< bytes per element (8 or 4)
  std::size_t count = 1;             ///< product of the shape (1 for a scalar)
};

/// An array read from a member, converted to double. `data` is always in C (row-major) order,
/// whatever order the file stored it in: element (i0, ..., in) is data[((i0 * s1 + i1) * s2 + ...)].
/// Integers (<i4, <i8) are converted exactly up to 2^53.
struct NpyArray {
  std::vector<std::size_t> shape;
  bool was_fortran_order = false;    ///< how the file stored it (informational)
  std::string descr;                 ///< the file's dtype
  std::vector<double> data;          ///< C order

  std::size_t size() const { return data.size(); }
  /// Element at a multi-index in C order; throws std::out_of_range on a wrong rank or index.
  double at(std::initializer_list<std::size_t> index) const;
};

/// Limits a reader applies beyond the checks against the archive itself.
struct NpzLimits {
  /// Largest array accepted, as bytes of the converted doubles (typical data: 165 MB).
  std::uint64_t max_array_bytes = 1ull << 30;
};

/// An open archive. Not copyable; movable.
class NpzArchive {
 public:
  /// Opens a file; NpzError when it cannot be read or is not a zip archive.
  static NpzArchive open(const std::string& path, NpzLimits limits = {});
  /// Opens an archive held in memory (copied); `name` stands for the file in messages.
  static NpzArchive fromBytes(std::string bytes, const std::string& name, NpzLimits limits = {});

  NpzArchive(NpzArchive&&) noexcept;
  NpzArchive& operator=(NpzArchive&&) noexcept;
  ~NpzArchive();

  const std::string& name() const;
  /// Member names as stored, in archive order ("K.npy", "features.npy", ...).
  std::vector<std::string> members() const;
  /// Keys: the members whose name ends in ".npy", without it (what numpy's np.load lists).
  std::vector<std::string> keys() const;
  bool hasKey(const std::string& key) const;

  /// The header of a member (by its full name); NpzError when missing or malformed.
  NpyHeader header(const std::string& member) const;
  /// The whole array of a member (by its full name).
  NpyArray readMember(const std::string& member) const;
  /// The array of a key: readMember(key + ".npy").
  NpyArray read(const std::string& key) const;

 private:
  struct Impl;
  explicit NpzArchive(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Parses the .npy header at the start of `bytes` (what a member's first bytes hold). `where`
/// prefixes messages ("file: member 'm'"). `member_size` is the member's whole uncompressed
/// size; the shape must account for exactly member_size - data_offset bytes.
NpyHeader parseNpyHeader(const std::string& bytes, std::uint64_t member_size, const std::string& where);

/// "(4, 3950, 1106)", "(3,)", "()" as numpy prints a shape.
std::string formatShape(const std::vector<std::size_t>& shape);

}  // namespace sim
