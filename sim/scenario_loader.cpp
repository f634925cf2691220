// Scenario loader: YAML text -> (overrides applied to the tree, sim/scenario_overrides.hpp)
// -> validated sim::Scenario (sim/scenario_schema.hpp) -> canonical text for the hash.
// The reading itself is in those modules; this file is the public entry points.

#include "sim/scenario_loader.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "sim/scenario_overrides.hpp"
#include "sim/scenario_schema.hpp"
#include "sim/yaml_reader.hpp"
#include "slam/util/rng.hpp"

namespace sim {

std::string formatDiagnostic(const Diagnostic& d) {
  std::ostringstream os;
  os << d.file;
  if (d.line > 0) os << ':' << d.line << ':' << d.column;
  os << ": error: ";
  if (!d.path.empty()) os << d.path << ": ";
  os << d.message;
  return os.str();
}

std::string scenarioHash(const Scenario& s) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(slam::fnv1a64(s.canonical)));
  return buf;
}

namespace {

/// Uniform layout for the canonical text: maps in block style, lists of scalars in flow style.
void normaliseStyle(YAML::Node n) {
  if (n.IsMap()) {
    n.SetStyle(YAML::EmitterStyle::Block);
    for (auto it = n.begin(); it != n.end(); ++it) normaliseStyle(it->second);
  } else if (n.IsSequence()) {
    bool scalars = true;
    for (std::size_t i = 0; i < n.size(); ++i) scalars = scalars && n[i].IsScalar();
    n.SetStyle(scalars ? YAML::EmitterStyle::Flow : YAML::EmitterStyle::Block);
    for (std::size_t i = 0; i < n.size(); ++i) normaliseStyle(n[i]);
  }
}

/// yaml-cpp reports a tab in the indentation as, e.g., "illegal map value": name the tab when
/// the line of the error, or the one before it, holds one.
std::string tabHint(const std::string& text, const YAML::Mark& mark) {
  if (mark.line < 0) return "";
  std::size_t start = 0;
  for (int line = 0; line < mark.line - 1 && start != std::string::npos; ++line) {
    start = text.find('\n', start);
    if (start != std::string::npos) ++start;
  }
  if (start == std::string::npos) return "";
  for (int line = std::max(0, mark.line - 1); line <= mark.line; ++line) {
    const std::size_t end = text.find('\n', start);
    const std::string row = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    const std::size_t tab = row.find('\t');
    if (tab != std::string::npos)
      return "; line " + std::to_string(line + 1) + " holds a tab at column " + std::to_string(tab + 1) +
             ": YAML indents with spaces only";
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return "";
}

// Where the parser's documents start. yaml-cpp 0.7 (Debian 12) has a parser that can stop
// consuming input on a stray token (e.g. "[][][]," or ","): each further HandleNextDocument then
// reports the same empty document again at the same place, and YAML::LoadAll loops for ever
// while it fills the memory (fixed upstream in yaml-cpp 0.8, jbeder/yaml-cpp#1319; found by
// tools/fuzz). So the loader asks for two documents only and compares where they start.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

std::string nestingMessage() {
  return "nesting deeper than " + std::to_string(kMaxYamlNesting) +
         " levels (lists and maps inside each other); a scenario nests about 5";
}

}  // namespace

LoadResult loadScenarioText(const std::string& yaml_text, const std::string& file_label,
                            const std::vector<std::string>& overrides) {
  using namespace yaml;
  Diagnostics d(file_label);
  LoadResult result;
  YAML::Node root;
  try {
    std::istringstream in(yaml_text);
    YAML::Parser parser(in);
    DocumentStarts starts;
    if (parser.HandleNextDocument(starts) && parser.HandleNextDocument(starts) && starts.starts.size() == 2) {
      const YAML::Mark& first = starts.starts[0];
      const YAML::Mark& second = starts.starts[1];
      if (second.pos == first.pos) {
        // The parser is stuck on a token it cannot place (see DocumentStarts).
        d.error(second, "", "YAML syntax error: a token that cannot start a value here" + tabHint(yaml_text, second));
      } else {
        // A second document used to be ignored silently: whatever it said did not run.
        d.error(second, "",
                "a second YAML document (after '---', or a value after the first one ended): a scenario file "
                "holds one document");
      }
      result.errors = d.take();
      return result;
    }
    root = YAML::Load(yaml_text);
  } catch (const YAML::DeepRecursion& e) {
    // yaml-cpp's own limit, near 500 levels (it said "bad file").
    d.error(e.mark, "", nestingMessage());
    result.errors = d.take();
    return result;
  } catch (const YAML::ParserException& e) {
    d.error(e.mark, "", "YAML syntax error: " + e.msg + tabHint(yaml_text, e.mark));
    result.errors = d.take();
    return result;
  }

  if (!checkTree(d, root, yaml_text, kMaxYamlNesting, nestingMessage())) {
    // Errors found there (an unterminated quote above all) make every later one misleading.
    result.errors = d.take();
    return result;
  }

  std::vector<Override> applied(overrides.size());
  bool overrides_ok = true;
  for (std::size_t i = 0; i < overrides.size(); ++i)
    overrides_ok = applyOverride(d, root, overrides[i], static_cast<int>(i), applied[i]) && overrides_ok;
  d.setOverrides(&applied);  // a failed override keeps an empty path and attributes nothing

  Scenario s = readScenario(d, root, file_label);
  if (!d.empty() || !overrides_ok) {
    result.errors = d.take();
    return result;
  }
  normaliseStyle(root);
  YAML::Emitter out;
  out << root;
  s.canonical = out.c_str();
  result.scenario = std::move(s);
  return result;
}

LoadResult loadScenarioFile(const std::string& path, const std::vector<std::string>& overrides) {
  LoadResult r;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    r.errors.push_back(Diagnostic{path, 0, 0, "", "is a folder; expected a scenario file (YAML)"});
    return r;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    r.errors.push_back(Diagnostic{path, 0, 0, "", "cannot open scenario file"});
    return r;
  }
  // Bounded read: a scenario is a few kB, and /dev/zero or a huge file must not exhaust memory.
  std::string text;
  std::vector<char> buf(1 << 16);
  while (in.read(buf.data(), static_cast<std::streamsize>(buf.size())) || in.gcount() > 0) {
    text.append(buf.data(), static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxScenarioBytes) {
      r.errors.push_back(Diagnostic{path, 0, 0, "", "larger than " + std::to_string(kMaxScenarioBytes >> 20) +
                                                        " MiB; a scenario file is a few kB of YAML"});
      return r;
    }
  }
  return loadScenarioText(text, path, overrides);
}

}  // namespace sim
