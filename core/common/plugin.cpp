#include "core/common/plugin.h"

#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <mutex>

#include "core/common/build_info.h"
#include "core/common/error.h"

namespace rasor {

void* pluginSymbol(const std::string& file_name, const char* symbol, const std::string& what) {
  static std::mutex mutex;
  static std::map<std::string, void*> handles;
  const std::string path = (std::filesystem::path(pluginDir()) / file_name).string();
  const std::lock_guard<std::mutex> lock(mutex);
  void*& handle = handles[path];
  if (!handle) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path, "plugin", what + " not found (RASOR_PLUGIN_DIR sets its folder)");
    // RTLD_NODELETE: a plugin may keep objects until exit (the chart plugin's QApplication).
    handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (!handle) {
      const char* why = dlerror();
      throw Error(path, "plugin", "cannot load the " + what + ": " + (why ? why : "unknown error"));
    }
  }
  void* entry = dlsym(handle, symbol);
  if (!entry) throw Error(path, "plugin", "not a " + what + " of this RASOR: no " + symbol);
  return entry;
}

}  // namespace rasor
