#pragma once
/// Paths of this build for the tests, from one generated source (tests/CMakeLists.txt), so the
/// test units themselves compile identically in every checkout (ccache hits across clones).
namespace rasor::test {

/// ../shared/data beside the checkout (used when $RASOR_DATA is not set).
const char* defaultDataDir();
/// Folder the tests write into (also their working directory).
const char* outputDir();
/// The rasor-cli binary of this build.
const char* cliPath();
/// The rasor (GUI) binary of this build.
const char* guiPath();

}  // namespace rasor::test
