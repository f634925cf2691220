#include "sim/io/npz.hpp"

#include <zip.h>

#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <utility>

namespace sim {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the .npy reader converts little-endian data by memcpy");

namespace {

// numpy itself refuses headers above 10000 bytes unless told otherwise; this leaves room.
constexpr std::size_t kMaxHeaderBytes = 1u << 20;
constexpr std::size_t kChunkBytes = 1u << 20;  // a multiple of every item size

[[noreturn]] void fail(const std::string& where, const std::string& what) { throw NpzError(where + ": " + what); }

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "'";
}

// A cursor over the header's Python dict literal.
class DictParser {
 public:
  DictParser(const std::string& text, std::string where) : s_(text), where_(std::move(where)) {}

  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }
  bool peek(char c) {
    ws();
    return i_ < s_.size() && s_[i_] == c;
  }
  void expect(char c, const char* what) {
    if (!peek(c)) bad(std::string("expected ") + what);
    ++i_;
  }
  std::string string() {
    ws();
    if (i_ >= s_.size() || (s_[i_] != '\'' && s_[i_] != '"')) bad("expected a quoted string");
    const char q = s_[i_++];
    const std::size_t start = i_;
    while (i_ < s_.size() && s_[i_] != q) {
      if (s_[i_] == '\\') bad("escapes in header strings are not supported");
      ++i_;
    }
    if (i_ >= s_.size()) bad("unterminated string");
    return s_.substr(start, i_++ - start);
  }
  bool boolean() {
    ws();
    if (s_.compare(i_, 4, "True") == 0) return i_ += 4, true;
    if (s_.compare(i_, 5, "False") == 0) return i_ += 5, false;
    bad("expected True or False for 'fortran_order'");
  }
  std::vector<std::size_t> tuple() {
    std::vector<std::size_t> out;
    expect('(', "'(' opening 'shape'");
    for (;;) {
      if (peek(')')) break;
      out.push_back(integer());
      if (peek(',')) {
        ++i_;
        continue;
      }
      if (!peek(')')) bad("expected ',' or ')' in 'shape'");
    }
    ++i_;
    // (3) is an int in Python, not a tuple: numpy never writes it.
    return out;
  }
  bool atEnd() {
    ws();
    return i_ == s_.size();
  }
  [[noreturn]] void bad(const std::string& what) const {
    std::ostringstream m;
    m << "malformed .npy header at character " << i_ << ": " << what;
    fail(where_, m.str());
  }

 private:
  std::size_t integer() {
    ws();
    const std::size_t start = i_;
    std::uint64_t v = 0;
    while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') {
      const std::uint64_t d = static_cast<std::uint64_t>(s_[i_] - '0');
      if (v > (std::numeric_limits<std::uint64_t>::max() - d) / 10) bad("a dimension of 'shape' overflows");
      v = v * 10 + d;
      ++i_;
    }
    if (i_ == start) bad("expected a non-negative integer in 'shape'");
    if (i_ < s_.size() && s_[i_] == 'L') ++i_;  // Python 2 longs, as old numpy wrote them
    if (v > std::numeric_limits<std::size_t>::max()) bad("a dimension of 'shape' overflows");
    return static_cast<std::size_t>(v);
  }

  std::string s_;
  std::string where_;
  std::size_t i_ = 0;
};

std::size_t itemSize(const std::string& descr, const std::string& where) {
  if (descr == "<f8" || descr == "<i8") return 8;
  if (descr == "<f4" || descr == "<i4") return 4;
  if (!descr.empty() && descr[0] == '>')
    fail(where, "big-endian dtype " + quoted(descr) + " is not supported (expected <f8, <f4, <i8 or <i4)");
  if (descr.find('O') != std::string::npos)
    fail(where, "object arrays (dtype " + quoted(descr) + ") are not supported");
  fail(where, "unsupported dtype " + quoted(descr) + " (expected <f8, <f4, <i8 or <i4)");
}

// Little-endian bytes of `n` items of `descr` to doubles appended to `out`.
void convert(const unsigned char* p, std::size_t n, const std::string& descr, std::vector<double>& out) {
  if (descr == "<f8") {
    for (std::size_t k = 0; k < n; ++k, p += 8) {
      double v;
      std::memcpy(&v, p, 8);
      out.push_back(v);
    }
  } else if (descr == "<f4") {
    for (std::size_t k = 0; k < n; ++k, p += 4) {
      float v;
      std::memcpy(&v, p, 4);
      out.push_back(static_cast<double>(v));
    }
  } else if (descr == "<i8") {
    for (std::size_t k = 0; k < n; ++k, p += 8) {
      std::int64_t v;
      std::memcpy(&v, p, 8);
      out.push_back(static_cast<double>(v));
    }
  } else {
    for (std::size_t k = 0; k < n; ++k, p += 4) {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      out.push_back(static_cast<double>(v));
    }
  }
}

// Column-major data of `shape` to row-major.
std::vector<double> fortranToC(const std::vector<double>& f, const std::vector<std::size_t>& shape) {
  const std::size_t rank = shape.size();
  if (f.empty() || rank < 2) return f;
  std::vector<double> c(f.size());
  std::vector<std::size_t> stride_c(rank, 1);
  for (std::size_t d = rank - 1; d-- > 0;) stride_c[d] = stride_c[d + 1] * shape[d + 1];
  std::vector<std::size_t> idx(rank, 0);
  std::size_t off_c = 0;
  for (std::size_t k = 0; k < f.size(); ++k) {
    c[off_c] = f[k];
    // Advance the Fortran multi-index (first dimension fastest) and the C offset with it.
    for (std::size_t d = 0; d < rank; ++d) {
      if (++idx[d] < shape[d]) {
        off_c += stride_c[d];
        break;
      }
      off_c -= (shape[d] - 1) * stride_c[d];
      idx[d] = 0;
    }
  }
  return c;
}

struct ZipFile {
  zip_file_t* f = nullptr;
  ~ZipFile() {
    if (f) zip_fclose(f);
  }
};

}  // namespace

std::string formatShape(const std::vector<std::size_t>& shape) {
  std::ostringstream s;
  s << "(";
  for (std::size_t d = 0; d < shape.size(); ++d) s << (d ? ", " : "") << shape[d];
  if (shape.size() == 1) s << ",";
  s << ")";
  return s.str();
}

double NpyArray::at(std::initializer_list<std::size_t> index) const {
  if (index.size() != shape.size()) throw std::out_of_range("NpyArray::at: wrong number of indices");
  std::size_t off = 0;
  std::size_t d = 0;
  for (std::size_t i : index) {
    if (i >= shape[d]) throw std::out_of_range("NpyArray::at: index out of range");
    off = off * shape[d] + i;
    ++d;
  }
  return data[off];
}

NpyHeader parseNpyHeader(const std::string& bytes, std::uint64_t member_size, const std::string& where) {
  static const char kMagic[] = "\x93NUMPY";
  if (member_size < 10 || bytes.size() < 10)
    fail(where, "truncated: " + std::to_string(member_size) + " bytes, shorter than a .npy preamble");
  if (bytes.compare(0, 6, kMagic, 6) != 0) fail(where, "not a .npy array (bad magic " + quoted(bytes.substr(0, 6)) + ")");
  NpyHeader h;
  h.major = static_cast<unsigned char>(bytes[6]);
  h.minor = static_cast<unsigned char>(bytes[7]);
  if (h.major < 1 || h.major > 3)
    fail(where, ".npy format version " + std::to_string(h.major) + "." + std::to_string(h.minor) +
                    " is not supported (expected 1.0, 2.0 or 3.0)");
  const std::size_t preamble = h.major == 1 ? 10 : 12;
  if (member_size < preamble || bytes.size() < preamble)
    fail(where, "truncated: " + std::to_string(member_size) + " bytes, shorter than a .npy preamble");
  std::uint64_t len = static_cast<unsigned char>(bytes[8]) | static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[9])) << 8;
  if (h.major > 1)
    len |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[10])) << 16 |
           static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[11])) << 24;
  if (len > kMaxHeaderBytes)
    fail(where, ".npy header length " + std::to_string(len) + " exceeds " + std::to_string(kMaxHeaderBytes) + " bytes");
  if (preamble + len > member_size || preamble + len > bytes.size())
    fail(where, "truncated: the .npy header claims " + std::to_string(len) + " bytes, but the member holds " +
                    std::to_string(member_size - preamble) + " after its preamble");
  h.data_offset = preamble + static_cast<std::size_t>(len);

  DictParser p(bytes.substr(preamble, static_cast<std::size_t>(len)), where);
  bool have_descr = false, have_order = false, have_shape = false;
  p.expect('{', "'{' opening the header dict");
  while (!p.peek('}')) {
    const std::string key = p.string();
    p.expect(':', "':' after a key");
    bool* seen = nullptr;
    if (key == "descr") {
      if (p.peek('[')) fail(where, "structured dtypes (a list in 'descr') are not supported");
      h.descr = p.string();
      seen = &have_descr;
    } else if (key == "fortran_order") {
      h.fortran_order = p.boolean();
      seen = &have_order;
    } else if (key == "shape") {
      h.shape = p.tuple();
      seen = &have_shape;
    } else {
      p.bad("unexpected key " + quoted(key) + " (expected 'descr', 'fortran_order', 'shape')");
    }
    if (*seen) p.bad("key " + quoted(key) + " given twice");
    *seen = true;
    if (p.peek(',')) {
      p.expect(',', "','");
    } else if (!p.peek('}')) {
      p.bad("expected ',' or '}' after a value");
    }
  }
  p.expect('}', "'}'");
  if (!p.atEnd()) p.bad("text after the header dict");
  if (!have_descr || !have_order || !have_shape)
    fail(where, std::string("the .npy header lacks '") + (!have_descr ? "descr" : !have_order ? "fortran_order" : "shape") + "'");

  h.item_size = itemSize(h.descr, where);
  // An empty dimension makes the array empty whatever the others say.
  std::uint64_t count = 1;
  bool overflow = false;
  bool empty = false;
  for (std::size_t d : h.shape) {
    if (d == 0) empty = true;
    else if (count > std::numeric_limits<std::uint64_t>::max() / d) overflow = true;
    else count *= d;
  }
  if (empty) count = 0, overflow = false;
  const std::uint64_t data_bytes = member_size - h.data_offset;
  if (overflow || count > std::numeric_limits<std::uint64_t>::max() / h.item_size)
    fail(where, "header says shape " + formatShape(h.shape) + " of " + h.descr +
                    ", whose size overflows, but the member holds " + std::to_string(data_bytes) + " bytes");
  if (count * h.item_size != data_bytes)
    fail(where, "header says shape " + formatShape(h.shape) + " of " + h.descr + " = " +
                    std::to_string(count * h.item_size) + " bytes, but the member holds " +
                    std::to_string(data_bytes) + " bytes after its " + std::to_string(h.data_offset) + "-byte header");
  h.count = static_cast<std::size_t>(count);
  return h;
}

struct NpzArchive::Impl {
  std::string name;
  std::string bytes;  // the archive for fromBytes (libzip reads it in place)
  NpzLimits limits;
  zip_t* zip = nullptr;
  ~Impl() {
    if (zip) zip_discard(zip);
  }

  std::string where(const std::string& member) const { return name + ": member " + quoted(member); }

  zip_uint64_t locate(const std::string& member, zip_stat_t* st) const {
    const zip_int64_t i = zip_name_locate(zip, member.c_str(), ZIP_FL_ENC_RAW);
    if (i < 0) fail(where(member), "no such member in the archive");
    zip_stat_init(st);
    if (zip_stat_index(zip, static_cast<zip_uint64_t>(i), 0, st) != 0 || !(st->valid & ZIP_STAT_SIZE))
      fail(where(member), std::string("cannot stat: ") + zip_strerror(zip));
    return static_cast<zip_uint64_t>(i);
  }

  // Reads up to n bytes; fewer only at the end of the member.
  std::size_t readSome(ZipFile& f, void* buf, std::size_t n, const std::string& member) const {
    std::size_t got = 0;
    while (got < n) {
      const zip_int64_t r = zip_fread(f.f, static_cast<char*>(buf) + got, n - got);
      if (r < 0) fail(where(member), std::string("cannot read: ") + zip_file_strerror(f.f));
      if (r == 0) break;
      got += static_cast<std::size_t>(r);
    }
    return got;
  }

  void openMember(ZipFile& f, zip_uint64_t index, const std::string& member) const {
    f.f = zip_fopen_index(zip, index, 0);
    if (!f.f) fail(where(member), std::string("cannot open: ") + zip_strerror(zip));
  }

  // Opens the member and reads its header; `f` is left at the start of the data. Bytes are
  // read only as far as the preamble's length, checked against the member's size, allows.
  NpyHeader readHeader(ZipFile& f, const std::string& member) const {
    zip_stat_t st;
    const zip_uint64_t index = locate(member, &st);
    openMember(f, index, member);
    const std::uint64_t size = st.size;
    auto readMore = [&](std::string& head, std::size_t n) {
      const std::size_t have = head.size();
      head.resize(have + n);
      head.resize(have + readSome(f, head.data() + have, n, member));
    };
    std::string head;
    readMore(head, static_cast<std::size_t>(std::min<std::uint64_t>(size, 10)));
    if (head.size() == 10 && head.compare(0, 6, "\x93NUMPY", 6) == 0 && head[6] >= 2 && head[6] <= 3 && size >= 12)
      readMore(head, 2);
    const std::size_t preamble = head.size() > 6 && head[6] >= 2 ? 12 : 10;
    if (head.size() == preamble) {
      std::uint64_t len = static_cast<unsigned char>(head[8]) | static_cast<std::uint64_t>(static_cast<unsigned char>(head[9])) << 8;
      if (preamble == 12)
        len |= static_cast<std::uint64_t>(static_cast<unsigned char>(head[10])) << 16 |
               static_cast<std::uint64_t>(static_cast<unsigned char>(head[11])) << 24;
      if (len <= kMaxHeaderBytes && preamble + len <= size) {
        readMore(head, static_cast<std::size_t>(len));
        if (head.size() < preamble + len) fail(where(member), "truncated: the archive ends inside the .npy header");
      }
    }
    return parseNpyHeader(head, size, where(member));
  }
};

NpzArchive::NpzArchive(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
NpzArchive::NpzArchive(NpzArchive&&) noexcept = default;
NpzArchive& NpzArchive::operator=(NpzArchive&&) noexcept = default;
NpzArchive::~NpzArchive() = default;

NpzArchive NpzArchive::open(const std::string& path, NpzLimits limits) {
  auto impl = std::make_unique<Impl>();
  impl->name = path;
  impl->limits = limits;
  int code = 0;
  impl->zip = zip_open(path.c_str(), ZIP_RDONLY, &code);
  if (!impl->zip) {
    zip_error_t e;
    zip_error_init_with_code(&e, code);
    const std::string what = zip_error_strerror(&e);
    zip_error_fini(&e);
    fail(path, "cannot open as a zip archive: " + what);
  }
  return NpzArchive(std::move(impl));
}

NpzArchive NpzArchive::fromBytes(std::string bytes, const std::string& name, NpzLimits limits) {
  auto impl = std::make_unique<Impl>();
  impl->name = name;
  impl->limits = limits;
  impl->bytes = std::move(bytes);
  zip_error_t e;
  zip_error_init(&e);
  zip_source_t* src = zip_source_buffer_create(impl->bytes.data(), impl->bytes.size(), 0, &e);
  if (src) {
    impl->zip = zip_open_from_source(src, ZIP_RDONLY, &e);
    if (!impl->zip) zip_source_free(src);
  }
  if (!impl->zip) {
    const std::string what = zip_error_strerror(&e);
    zip_error_fini(&e);
    fail(name, "cannot open as a zip archive: " + what);
  }
  zip_error_fini(&e);
  return NpzArchive(std::move(impl));
}

const std::string& NpzArchive::name() const { return impl_->name; }

std::vector<std::string> NpzArchive::members() const {
  std::vector<std::string> out;
  const zip_int64_t n = zip_get_num_entries(impl_->zip, 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    const char* s = zip_get_name(impl_->zip, static_cast<zip_uint64_t>(i), ZIP_FL_ENC_RAW);
    if (!s) fail(impl_->name, "entry " + std::to_string(i) + " has no name: " + zip_strerror(impl_->zip));
    out.emplace_back(s);
  }
  return out;
}

std::vector<std::string> NpzArchive::keys() const {
  std::vector<std::string> out;
  for (const std::string& m : members())
    if (m.size() > 4 && m.compare(m.size() - 4, 4, ".npy") == 0) out.push_back(m.substr(0, m.size() - 4));
  return out;
}

bool NpzArchive::hasKey(const std::string& key) const {
  return zip_name_locate(impl_->zip, (key + ".npy").c_str(), ZIP_FL_ENC_RAW) >= 0;
}

NpyHeader NpzArchive::header(const std::string& member) const {
  ZipFile f;
  return impl_->readHeader(f, member);
}

NpyArray NpzArchive::readMember(const std::string& member) const {
  ZipFile f;
  const NpyHeader h = impl_->readHeader(f, member);
  const std::string where = impl_->where(member);
  if (static_cast<std::uint64_t>(h.count) > impl_->limits.max_array_bytes / sizeof(double))
    fail(where, "shape " + formatShape(h.shape) + " has " + std::to_string(h.count) + " elements, more than the limit of " +
                    std::to_string(impl_->limits.max_array_bytes) + " bytes as double");

  NpyArray a;
  a.shape = h.shape;
  a.was_fortran_order = h.fortran_order;
  a.descr = h.descr;
  // The header's size was checked against the member's; the memory is touched only as data
  // actually arrives, so an archive that lies about its member sizes fails as truncated.
  a.data.reserve(h.count);
  const std::size_t total = h.count * h.item_size;
  std::vector<unsigned char> chunk(std::min(kChunkBytes, std::max<std::size_t>(total, 16)));
  std::size_t done = 0;
  while (done < total) {
    const std::size_t want = std::min(chunk.size(), total - done);
    const std::size_t have = impl_->readSome(f, chunk.data(), want, member);
    if (have < want)
      fail(where, "truncated: the data ends after " + std::to_string(done + have) + " of " + std::to_string(total) + " bytes");
    convert(chunk.data(), want / h.item_size, h.descr, a.data);
    done += want;
  }
  // Reading past the end makes libzip check the CRC and catches members longer than stated.
  unsigned char extra;
  if (impl_->readSome(f, &extra, 1, member) != 0)
    fail(where, "the member holds more data than its size says");
  if (h.fortran_order) a.data = fortranToC(a.data, a.shape);
  return a;
}

NpyArray NpzArchive::read(const std::string& key) const { return readMember(key + ".npy"); }

}  // namespace sim
