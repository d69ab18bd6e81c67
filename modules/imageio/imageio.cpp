#include "imageio/imageio.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "core/error.h"

namespace nytr::imageio {

namespace {

constexpr const char* kPluginName = "libnytr_imageio.so";

std::vector<std::string> candidates() {
  // An explicit choice is the only one tried.
  if (const char* env = std::getenv("NYTR_IMAGEIO_PLUGIN"); env && *env) return {env};
  std::vector<std::string> out;
  std::error_code ec;
  std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) out.push_back((exe.parent_path() / kPluginName).string());
  out.push_back(NYTR_IMAGEIO_BUILD_PATH);
  return out;
}

const Backend* load() {
  std::string tried;
  for (const std::string& path : candidates()) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      tried += "\n  " + path + ": no such file";
      continue;
    }
    void* lib = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
      const char* e = dlerror();
      tried += "\n  " + path + ": " + (e ? e : "cannot be loaded");
      continue;
    }
    using Entry = const Backend* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(lib, "nytr_imageio_backend_v1"));
    if (!entry) {
      tried += "\n  " + path + ": not a nytr image plugin (no nytr_imageio_backend_v1)";
      continue;
    }
    return entry();  // never dlclosed: the backend and OpenImageIO's caches live until exit
  }
  throw RuntimeError("cannot load the image plugin " + std::string(kPluginName) +
                     " (OpenImageIO, GDAL); tried:" + tried);
}

}  // namespace

const Backend& backend() {
  static const Backend* b = load();  // a failed load throws and is retried on the next call
  return *b;
}

}  // namespace nytr::imageio
