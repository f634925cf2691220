#include "cli_common.hpp"

#include <unistd.h>

#include <cerrno>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include "sim/montecarlo.hpp"
#include "sim/observe.hpp"
#include "sim/output_dir.hpp"
#include "sim/scenario_loader.hpp"

namespace cli {

namespace {
double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

int runReportingErrors(const std::string& verb, const std::function<int()>& body) {
  const std::string prefix = "slambot " + verb + ": ";
  try {
    return body();
  } catch (const sim::BatchError& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitBadInput;
  } catch (const sim::ObserveError& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitBadInput;
  } catch (const sim::OutputRefused& e) {  // an existing --out: nothing was touched
    std::cerr << prefix << e.what() << "\n";
    return kExitBadInput;
  } catch (const sim::OutputError& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitFailure;
  } catch (const std::exception& e) {  // a failure inside a run, OSMesa, the file system
    std::cerr << prefix << e.what() << "\n";
    return kExitFailure;
  } catch (...) {  // not a std::exception: still a message and an exit code, never terminate()
    std::cerr << prefix << "internal error: an exception of unknown type\n";
    return kExitFailure;
  }
}

bool loadOrReport(const std::string& path, const std::vector<std::string>& overrides, sim::Scenario* out,
                  bool writes) {
  sim::LoadResult r = sim::loadScenarioFile(path, overrides);
  for (const sim::Diagnostic& d : r.errors) std::cerr << sim::formatDiagnostic(d) << "\n";
  if (!r.ok()) {
    std::cerr << path << ": " << r.errors.size() << (r.errors.size() == 1 ? " error" : " errors")
              << (writes ? ", nothing written\n" : "\n");
    return false;
  }
  *out = std::move(*r.scenario);
  return true;
}

void checkResources(const std::string& what, const sim::ResourceEstimate& e, bool allow_large) {
  if (allow_large) return;
  std::string over;
  if (e.memory_bytes > kLargeMemoryBytes)
    over = "an estimated " + sim::formatBytes(e.memory_bytes) + " of memory (threshold " +
           sim::formatBytes(kLargeMemoryBytes) + ")";
  if (e.output_bytes > kLargeOutputBytes)
    over += (over.empty() ? "" : " and ") + std::string("up to ") + sim::formatBytes(e.output_bytes) +
            " of output (threshold " + sim::formatBytes(kLargeOutputBytes) + ")";
  if (over.empty()) return;
  throw std::invalid_argument(what + " would need " + over + " for " + e.basis +
                              "; pass --allow-large to start it anyway, or make it smaller");
}

Progress::Progress(std::string what) : what_(std::move(what)), tty_(::isatty(2)), start_(nowSeconds()) {}

void Progress::operator()(int done, int total, const std::string& extra) {
  const double secs = nowSeconds() - start_;
  const int pct = total > 0 ? (100 * done) / total : 100;
  std::string eta;
  if (done > 0 && done < total && secs > 1.0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, ", ETA %.0f s", secs / done * (total - done));
    eta = buf;
  }
  if (tty_) {
    if (done == total || secs - last_ > 0.1) {
      std::fprintf(stderr, "\r%s: %d/%d (%d%%%s)%s%s\033[K%s", what_.c_str(), done, total, pct, eta.c_str(),
                   extra.empty() ? "" : " ", extra.c_str(), done == total ? "\n" : "");
      last_ = secs;
    }
  } else if (pct / 10 > last_pct_ / 10 || done == total) {
    if (secs > 1.0 || done == total)
      std::fprintf(stderr, "%s: %d/%d (%d%%%s)%s%s\n", what_.c_str(), done, total, pct, eta.c_str(),
                   extra.empty() ? "" : " ", extra.c_str());
    last_pct_ = pct;
  }
}

const CLI::Validator kSeedRange(
    [](std::string& text) -> std::string {
      std::size_t i = 0;
      while (i < text.size() && text[i] == ' ') ++i;
      if (i == text.size() || !std::isdigit(static_cast<unsigned char>(text[i])))
        return "expected an integer from 0 to 9223372036854775807, got '" + text + "'";
      errno = 0;
      char* end = nullptr;
      const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
      if (*end != '\0') return "expected an integer from 0 to 9223372036854775807, got '" + text + "'";
      if (errno == ERANGE || v > 9223372036854775807ULL)
        return "'" + text + "' is above 2^63 - 1 = 9223372036854775807, the largest seed or run index";
      return "";
    },
    "0..2^63-1");

namespace {

CLI::Validator countValidator(long long lo) {
  return CLI::Validator(
      [lo](std::string& text) -> std::string {
        const std::string expected =
            "expected a whole number from " + std::to_string(lo) + " to 2147483647, got '" + text + "'";
        if (text.empty() || text.size() > 10 ||
            text.find_first_not_of("0123456789") != std::string::npos)
          return expected;
        const long long v = std::stoll(text);
        return v < lo || v > 2147483647LL ? expected : "";
      },
      lo == 0 ? "0..2^31-1" : "1..2^31-1");
}

CLI::Validator realValidator(bool positive) {
  return CLI::Validator(
      [positive](std::string& text) -> std::string {
        const std::string expected =
            std::string("expected a number ") + (positive ? "> 0" : ">= 0") + ", got '" + text + "'";
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) return expected;
        return (positive ? v > 0 : v >= 0) ? "" : expected;
      },
      positive ? "> 0" : ">= 0");
}

}  // namespace

const CLI::Validator kPositiveCount = countValidator(1);
const CLI::Validator kCount = countValidator(0);
const CLI::Validator kPositiveReal = realValidator(true);
const CLI::Validator kNonNegativeReal = realValidator(false);
const CLI::Validator kFolderName(
    [](std::string& text) -> std::string { return text.empty() ? "an empty folder name; give a folder" : ""; },
    "FOLDER");

std::vector<std::pair<int, CommandSetup>>& commandRegistry() {
  static std::vector<std::pair<int, CommandSetup>> r;
  return r;
}

RegisterCommand::RegisterCommand(int order, CommandSetup setup) { commandRegistry().emplace_back(order, std::move(setup)); }

void parseFrameRange(const std::string& text, int count, int* first, int* end) {
  const auto colon = text.find(':');
  auto number = [](const std::string& s, long* v) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 9) return false;
    *v = std::stol(s);
    return true;
  };
  long a = 0, b = 0;
  if (colon == std::string::npos || !number(text.substr(0, colon), &a) || !number(text.substr(colon + 1), &b))
    throw std::invalid_argument("--frames '" + text + "': expected A:B, two frame numbers (first, one past the last)");
  if (a >= b || b > count)
    throw std::invalid_argument("--frames '" + text + "': need 0 <= A < B <= " + std::to_string(count) +
                                " (the scenario has " + std::to_string(count) + " frames)");
  *first = static_cast<int>(a);
  *end = static_cast<int>(b);
}

}  // namespace cli
