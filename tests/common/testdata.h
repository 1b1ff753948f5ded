#pragma once
/// Test helpers shared by all RASOR test executables: where the real data lives, where output goes.
#include <QDir>
#include <QFileInfo>
#include <QString>
#include <QtTest>
#include <string>

#include "common/test_paths.h"
#include "core/common/build_info.h"

namespace rasor::test {

/// Root of the shared real data. $RASOR_DATA wins; otherwise ../shared/data beside the checkout.
inline QString dataRoot() {
  const QString env = qEnvironmentVariable("RASOR_DATA");
  return env.isEmpty() ? QString(defaultDataDir()) : env;
}

/// True when RASOR_DATA was set explicitly: then missing data is a failure, not a skip.
inline bool dataRequired() { return !qEnvironmentVariable("RASOR_DATA").isEmpty(); }

/// Absolute path of a file below the data root.
inline std::string dataFile(const QString& rel) { return (dataRoot() + "/" + rel).toStdString(); }

/// Folder for files a test writes (PNGs, PCDs); created on demand.
inline std::string outputPath(const QString& name) {
  QDir().mkpath(outputDir());
  return (QString(outputDir()) + "/" + name).toStdString();
}

}  // namespace rasor::test

/// Skips (data optional) or fails (RASOR_DATA set) when a real-data file is missing.
#define RASOR_REQUIRE_DATA(rel)                                                              \
  do {                                                                                       \
    if (!QFileInfo::exists(rasor::test::dataRoot() + "/" + (rel))) {                         \
      if (rasor::test::dataRequired())                                                       \
        QFAIL(qPrintable("RASOR_DATA is set but " + rasor::test::dataRoot() + "/" + (rel) +  \
                         " is missing"));                                                    \
      QSKIP(qPrintable("real data not found: " + rasor::test::dataRoot() + "/" + (rel)));    \
    }                                                                                        \
  } while (0)
