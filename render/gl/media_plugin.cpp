#include "render/gl/media_plugin.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include "slambot_version.inc"  // SLAMBOT_VERSION (build/generated)

#ifndef SLAMBOT_MEDIA_BUILD_PATH
#error "SLAMBOT_MEDIA_BUILD_PATH must name libslambot_media.so in the build tree (CMakeLists.txt)"
#endif
#ifndef SLAMBOT_MEDIA_INSTALL_PATH
#error "SLAMBOT_MEDIA_INSTALL_PATH must name libslambot_media.so in the install tree (CMakeLists.txt)"
#endif

namespace render {

GlBackend::~GlBackend() = default;
VideoSink::~VideoSink() = default;
VideoSource::~VideoSource() = default;
MediaPlugin::~MediaPlugin() = default;

namespace {

namespace fs = std::filesystem;
constexpr const char* kFile = "libslambot_media.so";

struct Loaded {
  const MediaPlugin* plugin = nullptr;
  std::string path;
  std::string failures;  // every place tried and why it failed
};

std::mutex& loadMutex() {
  static std::mutex m;
  return m;
}

Loaded& state() {
  static Loaded s;
  return s;
}

std::vector<std::string> candidates() {
  std::vector<std::string> c;
  // A file named by the user is the only one tried: silently loading another would hide the mistake.
  if (const char* env = std::getenv("SLAMBOT_MEDIA_LIBRARY"); env && *env) return {std::string(env)};
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&candidates), &info) && info.dli_fname && *info.dli_fname) {
    std::error_code ec;
    fs::path self = fs::canonical(fs::path(info.dli_fname), ec);
    if (ec) self = fs::path(info.dli_fname);
    const fs::path dir = self.parent_path();
    c.push_back((dir / kFile).string());
    c.push_back((dir / ".." / "lib" / "slambot" / kFile).lexically_normal().string());
    // The Python module in an install tree: <prefix>/lib/python3.X/dist-packages/slambot/.
    c.push_back((dir / ".." / ".." / ".." / "slambot" / kFile).lexically_normal().string());
  }
  c.emplace_back(SLAMBOT_MEDIA_BUILD_PATH);
  c.emplace_back(SLAMBOT_MEDIA_INSTALL_PATH);
  return c;
}

// Try one file; on failure append why to `failures`.
const MediaPlugin* tryLoad(const std::string& path, std::string* failures) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    *failures += "\n  " + path + ": no such file";
    return nullptr;
  }
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* e = dlerror();
    *failures += "\n  " + path + ": " + (e ? e : "dlopen failed");
    return nullptr;
  }
  using Entry = const MediaPlugin* (*)(const char*, const char**);
  auto entry = reinterpret_cast<Entry>(dlsym(handle, "slambot_media_plugin"));
  if (!entry) {
    *failures += "\n  " + path + ": no symbol slambot_media_plugin (not slambot's media library)";
    dlclose(handle);
    return nullptr;
  }
  const char* why = nullptr;
  const MediaPlugin* p = entry(SLAMBOT_VERSION, &why);
  if (!p) {
    *failures += "\n  " + path + ": " + (why ? why : "refused to load");
    dlclose(handle);
    return nullptr;
  }
  return p;  // the handle stays open for the life of the process
}

}  // namespace

const MediaPlugin& mediaPlugin() {
  std::lock_guard<std::mutex> lock(loadMutex());
  Loaded& s = state();
  if (s.plugin) return *s.plugin;
  std::string failures;
  std::vector<std::string> tried;
  for (const std::string& path : candidates()) {
    bool seen = false;
    for (const std::string& t : tried) seen = seen || t == path;
    if (seen) continue;
    tried.push_back(path);
    if (const MediaPlugin* p = tryLoad(path, &failures)) {
      s.plugin = p;
      s.path = path;
      return *p;
    }
  }
  throw std::runtime_error(std::string("rendering, PNG and video files need slambot's media library ") + kFile +
                           " (OSMesa, OpenCV imgcodecs and videoio), which could not be loaded; tried:" + failures +
                           "\n  (build it with the rest, or name it in SLAMBOT_MEDIA_LIBRARY)");
}

bool mediaPluginLoaded() {
  std::lock_guard<std::mutex> lock(loadMutex());
  return state().plugin != nullptr;
}

std::string mediaPluginPath() {
  std::lock_guard<std::mutex> lock(loadMutex());
  return state().path;
}

}  // namespace render
