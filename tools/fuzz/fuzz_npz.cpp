// Fuzz target: the .npz reader (sim/io/npz) and the visual-inertial dataset loader on it
// (sim/vislam). The input is an archive held in memory: every member is listed, its header
// parsed and its array read, then the whole is loaded as course data. NpzError is the expected
// refusal; any other exception, a crash or undefined behaviour is a finding. Arrays are capped
// at 64 MB so that an archive claiming a huge (but self-consistent) member stays within the
// fuzzer's memory limit; the cap is checked before anything is allocated.
//
// Built two ways (tools/fuzz/CMakeLists.txt): with libFuzzer (tools/fuzz/run) and with
// tools/fuzz/corpus_main.cpp, which replays the committed corpus tests/fuzz/npz/.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sim/io/npz.hpp"
#include "sim/vislam/vislam_dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  sim::NpzLimits limits;
  limits.max_array_bytes = 64u << 20;
  try {
    const sim::NpzArchive npz = sim::NpzArchive::fromBytes(bytes, "fuzz.npz", limits);
    for (const std::string& m : npz.members()) {
      try {
        const sim::NpyArray a = npz.readMember(m);
        std::size_t n = 1;
        for (std::size_t d : a.shape) n *= d;
        if (n != a.data.size()) __builtin_trap();
      } catch (const sim::NpzError& e) {
        if (std::string(e.what()).rfind("fuzz.npz: member '", 0) != 0) __builtin_trap();
      }
    }
  } catch (const sim::NpzError&) {
  }
  try {
    const sim::VislamDataset d = sim::loadVislamNpzBytes(bytes, "fuzz.npz", limits);
    if (d.frames.size() != d.t.size() || d.v_b.size() != d.t.size()) __builtin_trap();
    for (const auto& frame : d.frames)
      for (const auto& f : frame)
        if (f.id < 0 || f.id >= d.num_features) __builtin_trap();
  } catch (const sim::NpzError& e) {
    if (std::string(e.what()).rfind("fuzz.npz: ", 0) != 0) __builtin_trap();
  }
  return 0;
}
