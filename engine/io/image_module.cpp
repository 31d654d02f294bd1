#include "engine/io/image_module.hpp"

#include <dlfcn.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace occ::image_module {
namespace {

std::atomic<bool> gLoaded{false};

struct Loaded {
  const Api* api = nullptr;
  std::string error;  // why api is null
};

// Where the module may be: beside the executable first (an installed or copied occ), then where
// this build wrote it (the test executables live in build/tests/, the module in build/).
std::vector<std::string> candidates() {
  std::vector<std::string> out;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) out.push_back((exe.parent_path() / kFileName).string());
#ifdef OCC_IMAGE_MODULE_PATH
  if (out.empty() || out.front() != OCC_IMAGE_MODULE_PATH) out.push_back(OCC_IMAGE_MODULE_PATH);
#endif
  return out;
}

Loaded load() {
  Loaded l;
  std::string tried;
  for (const std::string& file : candidates()) {
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) {
      tried += (tried.empty() ? "" : ", ") + file;
      continue;
    }
    void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      l.error = "the image module " + file + " does not load: " + (why ? why : "unknown error");
      return l;
    }
    using Entry = const Api* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, kEntryPoint));
    const Api* api = entry ? entry() : nullptr;
    if (!api || api->abi != kImageModuleAbi) {
      l.error = "the image module " + file + " is not one of this build (rebuild occ)";
      return l;
    }
    l.api = api;
    gLoaded = true;
    return l;
  }
  l.error = "the image module " + std::string(kFileName) +
            " (OpenImageIO) is missing: looked for " + tried +
            " (build the occ_image_oiio target, or put it beside the executable)";
  return l;
}

}  // namespace

const Api& api(const std::string& path, bool reading) {
  static const Loaded loadedModule = load();
  if (!loadedModule.api)
    throw FileError(path + (reading ? ": cannot read image: " : ": cannot write: ") +
                    loadedModule.error);
  return *loadedModule.api;
}

bool loaded() {
  return gLoaded;
}

}  // namespace occ::image_module
