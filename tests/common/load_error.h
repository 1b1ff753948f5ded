#pragma once
/// One check for loaders' errors: loadScan(path) must throw E whose message names the file and
/// contains `needle`. Returns "" when it does, else what went wrong (for QCOMPARE against "").
#include <QString>

#include <exception>
#include <string>

#include "core/io/scan.h"

namespace rasor::test {

template <typename E>
QString expectLoadError(const std::string& path, const char* needle) {
  try {
    loadScan(path);
  } catch (const E& e) {
    const QString msg = QString::fromStdString(e.what());
    if (!msg.contains(QString::fromStdString(path))) return "message lacks file name: " + msg;
    if (!msg.contains(needle, Qt::CaseInsensitive)) return "message lacks '" + QString(needle) + "': " + msg;
    return "";
  } catch (const std::exception& e) {
    return QString("wrong exception type: ") + e.what();
  }
  return "no exception";
}

}  // namespace rasor::test
