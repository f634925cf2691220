#pragma once
// Writing small .npy members and .npz archives in a test (with libzip), to read them back
// with sim::NpzArchive: the layout numpy writes, or a deliberately broken one.

#include <zip.h>

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace slambot_test {

/// The dict of a .npy header as numpy writes it, e.g. "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }".
inline std::string npyDict(const std::string& descr, bool fortran, const std::vector<std::size_t>& shape) {
  std::string s = "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': (";
  for (std::size_t d = 0; d < shape.size(); ++d) s += (d ? ", " : "") + std::to_string(shape[d]);
  if (shape.size() == 1) s += ",";
  return s + "), }";
}

/// Preamble (magic, version, length) and the dict padded with spaces and '\n' to a multiple
/// of 64 bytes, as numpy does.
inline std::string npyHeader(const std::string& dict, int major = 1) {
  const std::size_t preamble = major == 1 ? 10 : 12;
  std::string body = dict;
  while ((preamble + body.size() + 1) % 64 != 0) body += ' ';
  body += '\n';
  std::string h = "\x93NUMPY";
  h += static_cast<char>(major);
  h += '\0';
  const std::uint32_t len = static_cast<std::uint32_t>(body.size());
  h += static_cast<char>(len & 0xff);
  h += static_cast<char>((len >> 8) & 0xff);
  if (major > 1) {
    h += static_cast<char>((len >> 16) & 0xff);
    h += static_cast<char>((len >> 24) & 0xff);
  }
  return h + body;
}

/// Little-endian bytes of `c_values` (given in C order for `shape`) as `descr`, laid out in
/// Fortran order when asked.
inline std::string npyData(const std::string& descr, bool fortran, const std::vector<std::size_t>& shape,
                           const std::vector<double>& c_values) {
  std::vector<double> v = c_values;
  if (fortran && shape.size() >= 2) {
    // Fortran position of each C index.
    std::size_t n = 1;
    for (std::size_t d : shape) n *= d;
    REQUIRE(n == c_values.size());
    std::vector<std::size_t> idx(shape.size(), 0);
    for (std::size_t c = 0; c < n; ++c) {
      std::size_t f = 0, stride = 1;
      for (std::size_t d = 0; d < shape.size(); ++d) f += idx[d] * stride, stride *= shape[d];
      v[f] = c_values[c];
      for (std::size_t d = shape.size(); d-- > 0;) {
        if (++idx[d] < shape[d]) break;
        idx[d] = 0;
      }
    }
  }
  std::string out;
  for (double x : v) {
    char b[8];
    if (descr == "<f8") {
      std::memcpy(b, &x, 8);
      out.append(b, 8);
    } else if (descr == "<f4") {
      const float f = static_cast<float>(x);
      std::memcpy(b, &f, 4);
      out.append(b, 4);
    } else if (descr == "<i8") {
      const std::int64_t i = static_cast<std::int64_t>(x);
      std::memcpy(b, &i, 8);
      out.append(b, 8);
    } else {
      const std::int32_t i = static_cast<std::int32_t>(x);
      std::memcpy(b, &i, 4);
      out.append(b, 4);
    }
  }
  return out;
}

/// A whole .npy member.
inline std::string npy(const std::string& descr, bool fortran, const std::vector<std::size_t>& shape,
                       const std::vector<double>& c_values, int major = 1) {
  return npyHeader(npyDict(descr, fortran, shape), major) + npyData(descr, fortran, shape, c_values);
}

struct ZipMember {
  std::string name;
  std::string bytes;
  bool deflate = true;
};

/// Writes a zip archive of `members` (stored or deflated) to `path`.
inline void writeZip(const std::filesystem::path& path, const std::vector<ZipMember>& members) {
  int err = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  REQUIRE(z != nullptr);
  for (const ZipMember& m : members) {
    zip_source_t* src = zip_source_buffer(z, m.bytes.data(), m.bytes.size(), 0);
    REQUIRE(src != nullptr);
    const zip_int64_t i = zip_file_add(z, m.name.c_str(), src, ZIP_FL_ENC_UTF_8);
    REQUIRE(i >= 0);
    REQUIRE(zip_set_file_compression(z, static_cast<zip_uint64_t>(i), m.deflate ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0) == 0);
  }
  REQUIRE(zip_close(z) == 0);  // the buffers are read here, while `members` is alive
}

/// The compression method libzip reports for a member (ZIP_CM_STORE, ZIP_CM_DEFLATE).
inline int compressionOf(const std::filesystem::path& path, const std::string& member) {
  int err = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_RDONLY, &err);
  REQUIRE(z != nullptr);
  zip_stat_t st;
  zip_stat_init(&st);
  REQUIRE(zip_stat(z, member.c_str(), 0, &st) == 0);
  zip_discard(z);
  return st.comp_method;
}

}  // namespace slambot_test
