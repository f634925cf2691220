// The .npz reader (sim/io/npz): archives written here with libzip in every supported variant
// (stored and deflated, C and Fortran order, .npy v1/v2/v3, f8 f4 i8 i4) read back exactly,
// and each kind of bad input refused with an NpzError that names the file and the member.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "sim/io/npz.hpp"
#include "tests/support/files.hpp"
#include "tests/support/npz_writer.hpp"

namespace fs = std::filesystem;
using namespace slambot_test;
using sim::NpzArchive;
using sim::NpzError;

namespace {

fs::path tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_npz_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::vector<double> iota(std::size_t n, double scale) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = (static_cast<double>(i) - 7.0) * scale;
  return v;
}

// The message of the NpzError that `f` throws ("" when it throws none).
template <class F>
std::string npzErrorOf(F&& f) {
  try {
    f();
  } catch (const NpzError& e) {
    return e.what();
  }
  return "";
}

// An archive of one member `bytes` named m.npy; returns the error of reading it.
std::string errorReading(const fs::path& dir, const std::string& file, const std::string& bytes, bool deflate = false) {
  const fs::path p = dir / file;
  writeZip(p, {{"m.npy", bytes, deflate}});
  return npzErrorOf([&] { NpzArchive::open(p.string()).readMember("m.npy"); });
}

bool startsWith(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

}  // namespace

TEST_CASE("npz: every supported variant reads back exactly, in C order", "[unit][npz]") {
  const fs::path dir = tempDir("variants");
  const std::vector<std::size_t> shape{3, 4, 5};
  struct Variant {
    std::string descr;
    bool fortran;
    int major;
    bool deflate;
  };
  std::vector<Variant> variants;
  for (const char* descr : {"<f8", "<f4", "<i8", "<i4"})
    for (bool fortran : {false, true})
      for (int major : {1, 2, 3})
        for (bool deflate : {false, true}) variants.push_back({descr, fortran, major, deflate});
  // Values exact in every dtype: multiples of 3 for the ints, of 0.25 for the floats.
  std::vector<ZipMember> members;
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const Variant& v = variants[i];
    const double scale = v.descr[1] == 'i' ? 3.0 : 0.25;
    members.push_back({"a" + std::to_string(i) + ".npy", npy(v.descr, v.fortran, shape, iota(60, scale), v.major), v.deflate});
  }
  members.push_back({"scalar.npy", npy("<f8", false, {}, {0.537150653267923}), true});
  members.push_back({"vector.npy", npy("<f8", true, {4}, {1, 2, 3, 4}), false});
  members.push_back({"empty.npy", npy("<f8", false, {0, 3}, {}), false});
  members.push_back({"notes.txt", "not an array", false});
  const fs::path p = dir / "variants.npz";
  writeZip(p, members);
  REQUIRE(compressionOf(p, "a0.npy") == ZIP_CM_STORE);
  REQUIRE(compressionOf(p, "a1.npy") == ZIP_CM_DEFLATE);

  const NpzArchive npz = NpzArchive::open(p.string());
  CHECK(npz.members().size() == members.size());
  CHECK(npz.members()[0] == "a0.npy");
  CHECK(npz.keys().size() == members.size() - 1);  // notes.txt is no key
  CHECK(npz.hasKey("scalar"));
  CHECK_FALSE(npz.hasKey("notes.txt"));
  for (std::size_t i = 0; i < variants.size(); ++i) {
    const Variant& v = variants[i];
    INFO(v.descr << (v.fortran ? " Fortran" : " C") << " v" << v.major << (v.deflate ? " deflated" : " stored"));
    const sim::NpyHeader h = npz.header("a" + std::to_string(i) + ".npy");
    CHECK(h.major == v.major);
    CHECK(h.descr == v.descr);
    CHECK(h.fortran_order == v.fortran);
    CHECK(h.data_offset % 64 == 0);
    const sim::NpyArray a = npz.read("a" + std::to_string(i));
    CHECK(a.shape == shape);
    CHECK(a.was_fortran_order == v.fortran);
    CHECK(a.data == iota(60, v.descr[1] == 'i' ? 3.0 : 0.25));
    // at() indexes in C order whatever the storage: element (i, j, k) = iota[(i*4 + j)*5 + k].
    CHECK(a.at({2, 1, 3}) == iota(60, v.descr[1] == 'i' ? 3.0 : 0.25)[(2 * 4 + 1) * 5 + 3]);
  }
  const sim::NpyArray s = npz.read("scalar");
  CHECK(s.shape.empty());
  REQUIRE(s.size() == 1);
  CHECK(s.data[0] == 0.537150653267923);
  CHECK(npz.read("vector").data == std::vector<double>{1, 2, 3, 4});
  CHECK(npz.read("empty").size() == 0);
  CHECK(npz.read("empty").shape == std::vector<std::size_t>{0, 3});
  CHECK_THROWS_AS(npz.read("vector").at({4}), std::out_of_range);

  // The same bytes from memory.
  const NpzArchive mem = NpzArchive::fromBytes(slurp(p), "mem.npz");
  CHECK(mem.name() == "mem.npz");
  CHECK(mem.read("a13").data == npz.read("a13").data);
  fs::remove_all(dir);
}

TEST_CASE("npz: a Fortran-order matrix comes out transposed into C order", "[unit][npz]") {
  // Written by hand: the bytes 1 2 3 4 5 6 in Fortran order of shape (2, 3) are the matrix
  // [1 3 5; 2 4 6], which is 1 3 5 2 4 6 in C order.
  const fs::path dir = tempDir("fortran");
  const std::string bytes = npyHeader(npyDict("<f8", true, {2, 3})) + npyData("<f8", false, {6}, {1, 2, 3, 4, 5, 6});
  writeZip(dir / "f.npz", {{"m.npy", bytes, true}});
  const sim::NpyArray a = NpzArchive::open((dir / "f.npz").string()).read("m");
  CHECK(a.data == std::vector<double>{1, 3, 5, 2, 4, 6});
  CHECK(a.at({1, 0}) == 2);
  fs::remove_all(dir);
}

TEST_CASE("npz: the archive itself refused with the file's name", "[unit][npz]") {
  const fs::path dir = tempDir("archive");
  const std::string missing = (dir / "absent.npz").string();
  std::string e = npzErrorOf([&] { NpzArchive::open(missing); });
  CHECK(startsWith(e, missing + ": cannot open as a zip archive"));

  const fs::path text = dir / "text.npz";
  std::ofstream(text) << "this is not a zip archive at all, but long enough to look for one\n";
  e = npzErrorOf([&] { NpzArchive::open(text.string()); });
  CHECK(startsWith(e, text.string() + ": cannot open as a zip archive"));
  e = npzErrorOf([&] { NpzArchive::fromBytes("PK\x03\x04 garbage", "buf.npz"); });
  CHECK(startsWith(e, "buf.npz: cannot open as a zip archive"));

  // A zip cut short loses its central directory.
  writeZip(dir / "whole.npz", {{"m.npy", npy("<f8", false, {100}, iota(100, 1.0)), true}});
  const std::string whole = slurp(dir / "whole.npz");
  std::ofstream(dir / "cut.npz", std::ios::binary) << whole.substr(0, whole.size() / 2);
  e = npzErrorOf([&] { NpzArchive::open((dir / "cut.npz").string()); });
  CHECK(startsWith(e, (dir / "cut.npz").string() + ": cannot open as a zip archive"));

  // A member not there.
  e = npzErrorOf([&] { NpzArchive::open((dir / "whole.npz").string()).read("features"); });
  CHECK(e == (dir / "whole.npz").string() + ": member 'features.npy': no such member in the archive");
  fs::remove_all(dir);
}

TEST_CASE("npz: corrupted member data is refused (CRC, inflate)", "[unit][npz]") {
  const fs::path dir = tempDir("corrupt");
  // A stored member: change one data byte in place; the CRC no longer matches.
  const std::string data = npy("<f8", false, {64}, iota(64, 1.0));
  writeZip(dir / "stored.npz", {{"m.npy", data, false}});
  std::string z = slurp(dir / "stored.npz");
  const std::size_t at = z.find(data.substr(200, 16));
  REQUIRE(at != std::string::npos);
  z[at + 3] = static_cast<char>(z[at + 3] ^ 0x55);
  std::string e = npzErrorOf([&] { NpzArchive::fromBytes(z, "stored.npz").read("m"); });
  CHECK(startsWith(e, "stored.npz: member 'm.npy': cannot read"));

  // A deflated member: garble the middle of the compressed stream.
  writeZip(dir / "deflated.npz", {{"m.npy", npy("<f8", false, {4000}, iota(4000, 0.001)), true}});
  z = slurp(dir / "deflated.npz");
  for (std::size_t i = 200; i < 260; ++i) z[i] = static_cast<char>(0xff);
  e = npzErrorOf([&] { NpzArchive::fromBytes(z, "deflated.npz").read("m"); });
  CHECK(startsWith(e, "deflated.npz: member 'm.npy': "));
  fs::remove_all(dir);
}

TEST_CASE("npz: bad .npy members are refused naming file and member", "[unit][npz]") {
  const fs::path dir = tempDir("members");
  const auto prefix = [&](const std::string& file) { return (dir / file).string() + ": member 'm.npy': "; };
  std::string e;

  // Data shorter and longer than the shape says.
  const std::string h23 = npyHeader(npyDict("<f8", false, {2, 3}));
  e = errorReading(dir, "short.npz", h23 + npyData("<f8", false, {5}, iota(5, 1.0)));
  CHECK(e == prefix("short.npz") + "header says shape (2, 3) of <f8 = 48 bytes, but the member holds 40 bytes after its 128-byte header");
  e = errorReading(dir, "long.npz", h23 + npyData("<f8", false, {7}, iota(7, 1.0)), true);
  CHECK(startsWith(e, prefix("long.npz") + "header says shape (2, 3) of <f8 = 48 bytes, but the member holds 56 bytes"));
  // The real layout's size against a member of 100 data bytes: refused before any allocation.
  e = errorReading(dir, "features.npz", npyHeader(npyDict("<f8", false, {4, 3950, 1106})) + std::string(100, '\0'));
  CHECK(e == prefix("features.npz") + "header says shape (4, 3950, 1106) of <f8 = 139798400 bytes, but the member holds 100 bytes after its 128-byte header");

  // Absurd shapes: a product that overflows, and one far beyond the member.
  e = errorReading(dir, "overflow.npz", npyHeader(npyDict("<f8", false, {4294967296, 4294967296, 16})) + std::string(8, '\0'));
  CHECK(startsWith(e, prefix("overflow.npz") + "header says shape (4294967296, 4294967296, 16) of <f8, whose size overflows"));
  e = errorReading(dir, "times8.npz", npyHeader(npyDict("<f8", false, {2305843009213693952})) + std::string(8, '\0'));
  CHECK(startsWith(e, prefix("times8.npz") + "header says shape (2305843009213693952,) of <f8, whose size overflows"));
  e = errorReading(dir, "huge.npz", npyHeader(npyDict("<f8", false, {1000000000000})) + std::string(8, '\0'));
  CHECK(startsWith(e, prefix("huge.npz") + "header says shape (1000000000000,) of <f8 = 8000000000000 bytes"));
  e = errorReading(dir, "digits.npz", npyHeader("{'descr': '<f8', 'fortran_order': False, 'shape': (99999999999999999999,), }"));
  CHECK(startsWith(e, prefix("digits.npz") + "malformed .npy header"));
  CHECK(e.find("overflows") != std::string::npos);

  // Header and preamble.
  e = errorReading(dir, "tiny.npz", "\x93NUM");
  CHECK(startsWith(e, prefix("tiny.npz") + "truncated"));
  e = errorReading(dir, "magic.npz", "\x93NUMPX" + h23.substr(6) + std::string(48, '\0'));
  CHECK(startsWith(e, prefix("magic.npz") + "not a .npy array (bad magic"));
  std::string v4 = h23 + std::string(48, '\0');
  v4[6] = 4;
  e = errorReading(dir, "v4.npz", v4);
  CHECK(e == prefix("v4.npz") + ".npy format version 4.0 is not supported (expected 1.0, 2.0 or 3.0)");
  std::string longlen = h23;
  longlen[8] = static_cast<char>(0xff);
  longlen[9] = 0x7f;
  e = errorReading(dir, "headerlen.npz", longlen + std::string(48, '\0'));
  CHECK(startsWith(e, prefix("headerlen.npz") + "truncated: the .npy header claims 32767 bytes"));
  std::string v2huge = npyHeader(npyDict("<f8", false, {2}), 2);
  v2huge[11] = 0x7f;
  e = errorReading(dir, "v2len.npz", v2huge + std::string(16, '\0'));
  CHECK(startsWith(e, prefix("v2len.npz") + ".npy header length"));

  // Dtypes.
  const auto withDescr = [&](const std::string& descr) { return npyHeader(npyDict(descr, false, {2})) + std::string(16, '\0'); };
  e = errorReading(dir, "be.npz", withDescr(">f8"));
  CHECK(e == prefix("be.npz") + "big-endian dtype '>f8' is not supported (expected <f8, <f4, <i8 or <i4)");
  e = errorReading(dir, "obj.npz", withDescr("|O"));
  CHECK(e == prefix("obj.npz") + "object arrays (dtype '|O') are not supported");
  e = errorReading(dir, "i2.npz", withDescr("<i2"));
  CHECK(e == prefix("i2.npz") + "unsupported dtype '<i2' (expected <f8, <f4, <i8 or <i4)");
  e = errorReading(dir, "struct.npz", npyHeader("{'descr': [('x', '<f8')], 'fortran_order': False, 'shape': (2,), }") + std::string(16, '\0'));
  CHECK(e == prefix("struct.npz") + "structured dtypes (a list in 'descr') are not supported");

  // The dict.
  const auto dictError = [&](const std::string& file, const std::string& dict) {
    return errorReading(dir, file, npyHeader(dict) + std::string(16, '\0'));
  };
  CHECK(startsWith(dictError("nobrace.npz", "'descr': '<f8'"), prefix("nobrace.npz") + "malformed .npy header at character 0: expected '{'"));
  CHECK(dictError("noshape.npz", "{'descr': '<f8', 'fortran_order': False}") == prefix("noshape.npz") + "the .npy header lacks 'shape'");
  CHECK(dictError("extra.npz", "{'descr': '<f8', 'fortran_order': False, 'shape': (2,), 'x': 1}").find("unexpected key 'x'") != std::string::npos);
  CHECK(dictError("twice.npz", "{'descr': '<f8', 'descr': '<f8', 'fortran_order': False, 'shape': (2,)}").find("key 'descr' given twice") != std::string::npos);
  CHECK(dictError("order.npz", "{'descr': '<f8', 'fortran_order': 0, 'shape': (2,)}").find("expected True or False") != std::string::npos);
  CHECK(dictError("after.npz", "{'descr': '<f8', 'fortran_order': False, 'shape': (2,)} x").find("text after the header dict") != std::string::npos);
  CHECK(dictError("neg.npz", "{'descr': '<f8', 'fortran_order': False, 'shape': (-2,)}").find("non-negative integer") != std::string::npos);
  CHECK(dictError("open.npz", "{'descr': '<f8, 'fortran_order': False, 'shape': (2,)}").find("malformed .npy header") != std::string::npos);
  // Python 2 longs and double quotes, as old numpy and hand-written files have them, are fine.
  const fs::path ok = dir / "py2.npz";
  writeZip(ok, {{"m.npy", npyHeader("{\"descr\": \"<f8\", \"fortran_order\": False, \"shape\": (2L,)}") + npyData("<f8", false, {2}, {5, 6}), false}});
  CHECK(NpzArchive::open(ok.string()).read("m").data == std::vector<double>{5, 6});
  fs::remove_all(dir);
}

TEST_CASE("npz: the array-size limit is applied before reading", "[unit][npz]") {
  const fs::path dir = tempDir("limit");
  writeZip(dir / "big.npz", {{"m.npy", npy("<f4", false, {1000}, iota(1000, 0.5)), true}});
  sim::NpzLimits limits;
  limits.max_array_bytes = 4000;  // 1000 floats are 8000 bytes as double
  const std::string e = npzErrorOf([&] { NpzArchive::open((dir / "big.npz").string(), limits).read("m"); });
  CHECK(e == (dir / "big.npz").string() + ": member 'm.npy': shape (1000,) has 1000 elements, more than the limit of 4000 bytes as double");
  limits.max_array_bytes = 8000;
  CHECK(NpzArchive::open((dir / "big.npz").string(), limits).read("m").size() == 1000);
  fs::remove_all(dir);
}

TEST_CASE("npz: archives written by numpy (np.savez, np.savez_compressed, v2/v3 headers)", "[unit][npz]") {
  // The seed corpus of the fuzz target, made with numpy (tests/fuzz/npz/).
  const fs::path corpus = fs::path(SLAMBOT_SOURCE_DIR) / "tests/fuzz/npz";
  const NpzArchive stored = NpzArchive::open((corpus / "savez_stored_mixed.npz").string());
  CHECK(stored.keys() == std::vector<std::string>{"a", "b", "c", "d", "e", "empty"});
  const sim::NpyArray a = stored.read("a");  // np.asfortranarray(np.arange(12.0).reshape(3, 4))
  CHECK(a.was_fortran_order);
  for (std::size_t i = 0; i < 12; ++i) CHECK(a.data[i] == static_cast<double>(i));
  CHECK(stored.read("b").data == std::vector<double>{0.6});
  CHECK(stored.read("c").data == std::vector<double>{0, 1, 2, 3, 4, 5});
  CHECK(stored.read("d").data == std::vector<double>{0, 1, 2, 3, 4});
  const sim::NpyArray e = stored.read("e");  // np.linspace(0, 1, 6, dtype=f4).reshape(3, 2, order="F")
  CHECK(e.descr == "<f4");
  CHECK(e.at({0, 1}) == static_cast<double>(0.6f));
  CHECK(e.at({2, 0}) == static_cast<double>(0.4f));
  CHECK(stored.read("empty").shape == std::vector<std::size_t>{0, 3});

  const sim::NpyArray m = NpzArchive::open((corpus / "savez_compressed_fortran.npz").string()).read("m");
  CHECK(m.shape == std::vector<std::size_t>{2, 3, 4});
  for (std::size_t i = 0; i < 24; ++i) CHECK(m.data[i] == static_cast<double>(i));

  const NpzArchive versions = NpzArchive::open((corpus / "versions_2_3.npz").string());
  CHECK(versions.header("v1.npy").major == 1);
  CHECK(versions.header("v2.npy").major == 2);
  CHECK(versions.header("v3.npy").major == 3);
  CHECK(versions.read("v3").data == versions.read("v1").data);

  const NpzArchive refusals = NpzArchive::open((corpus / "refusals.npz").string());
  for (const char* key : {"be", "i2", "c16", "short"}) {
    INFO(key);
    CHECK_THROWS_AS(refusals.read(key), NpzError);
  }
}
