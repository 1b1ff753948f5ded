#pragma once
/// Facts about this build that differ between checkouts, and where the run-time data is. The
/// checkout's path lives in one generated source file (build_info.cpp.in) instead of compile
/// definitions, so every other translation unit compiles identically in any clone and ccache hits
/// across checkouts and CI clones.
#include <string>

namespace rasor {

/// Root of the source tree this binary was built from.
const std::string& sourceDir();

/// Root of the files RASOR reads at run time (`resources/`, `scenes/`), decided once per process:
/// `$RASOR_HOME` when set; else `PREFIX/share/rasor` when the running executable lives in
/// `PREFIX/bin` of an installation (the Debian package, `cmake --install`); else the source tree.
const std::string& resourceRoot();

/// Folder of the run-time plugins (the chart exporter, which needs Qt, loaded only by the
/// commands that draw charts): `$RASOR_PLUGIN_DIR` when set; else `PREFIX/<libdir>/rasor` of an
/// installation; else the build tree's `plugins/` folder.
const std::string& pluginDir();

}  // namespace rasor
