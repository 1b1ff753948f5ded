#pragma once
/// Run-time plugins: parts of RASOR that need a heavy library only some commands use (Qt for
/// charts, PCL's VTK-linked surface module for the PCL baselines) are shared objects in
/// pluginDir() (build_info.h), loaded on first use, so every other start skips those libraries.
#include <string>

namespace rasor {

/// Loads `file_name` from pluginDir() (once per process; never unloaded) and returns its entry
/// point `symbol`. Throws Error naming the plugin file when it is missing, cannot be loaded (the
/// loader's message, e.g. a missing library) or lacks the symbol; `what` names the plugin for
/// the user ("chart plugin").
void* pluginSymbol(const std::string& file_name, const char* symbol, const std::string& what);

}  // namespace rasor
