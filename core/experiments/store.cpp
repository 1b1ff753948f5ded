#include "core/experiments/store.h"

#include <sqlite3.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "core/common/error.h"
#include "core/common/json.h"
#include "core/segmentation/lookup.h"
#include "core/segmentation/segmenter.h"

namespace rasor {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// sqlite's message, with a full disk spelled as every other writer spells it.
/// sqlite reports a full disk as SQLITE_FULL or, when a write of its WAL or shared memory fails,
/// as a bare "disk I/O error"; the system's errno tells which.
std::string dbMessage(sqlite3* db, const char* msg) {
  const int code = db ? (sqlite3_errcode(db) & 0xff) : SQLITE_OK;
  const int sys = db ? sqlite3_system_errno(db) : 0;
  if (code == SQLITE_FULL || sys == ENOSPC) return std::string("No space left on device (") + msg + ")";
  if (code == SQLITE_IOERR && sys != 0) return std::string(msg) + ": " + std::strerror(sys);
  return msg;
}

/// A prepared statement that finalizes itself.
class Stmt {
 public:
  Stmt(sqlite3* db, const std::string& sql, const std::string& path) : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s_, nullptr) != SQLITE_OK)
      throw FormatError(path, "sql", std::string("cannot prepare '") + sql + "': " + sqlite3_errmsg(db));
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt& bind(int i, long long v) { check(sqlite3_bind_int64(s_, i, v)); return *this; }
  Stmt& bind(int i, double v) {
    check(std::isfinite(v) ? sqlite3_bind_double(s_, i, v) : sqlite3_bind_null(s_, i));
    return *this;
  }
  Stmt& bind(int i, const std::string& v) { check(sqlite3_bind_text(s_, i, v.c_str(), -1, SQLITE_TRANSIENT)); return *this; }
  /// True while there is a row.
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw IoError(path_, "sql", "database error: " + dbMessage(db_, sqlite3_errmsg(db_)));
  }
  void run() { while (step()) {} }
  long long integer(int c) const { return sqlite3_column_int64(s_, c); }
  double real(int c) const { return sqlite3_column_type(s_, c) == SQLITE_NULL ? NAN : sqlite3_column_double(s_, c); }
  std::string text(int c) const {
    const auto* t = sqlite3_column_text(s_, c);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) throw IoError(path_, "sql", std::string("cannot bind value: ") + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
  std::string path_;
};

void exec(sqlite3* db, const std::string& sql, const std::string& path) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = dbMessage(db, err ? err : "unknown");
    sqlite3_free(err);
    throw IoError(path, "sql", "database error: " + msg);
  }
}

sqlite3* openDb(const std::string& path, bool create) {
  sqlite3* db = nullptr;
  const int flags = create ? (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) : SQLITE_OPEN_READONLY;
  if (sqlite3_open_v2(path.c_str(), &db, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db ? dbMessage(db, sqlite3_errmsg(db)) : "out of memory";
    sqlite3_close(db);
    throw IoError(path, "", "cannot open results database: " + msg);
  }
  sqlite3_busy_timeout(db, 5000);
  return db;
}

std::string meta(sqlite3* db, const std::string& key, const std::string& path) {
  Stmt s(db, "SELECT value FROM meta WHERE key = ?", path);
  s.bind(1, key);
  return s.step() ? s.text(0) : std::string();
}

std::string nowIso() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

json scanListJson(const std::vector<StoredScene>& scenes, const std::vector<StoredScan>& scans) {
  json j = json::array();
  for (const auto& s : scans) j.push_back({scenes[s.scene].name, s.scan_index, s.source});
  return j;
}

}  // namespace

std::unique_ptr<ResultStore> ResultStore::openForSweep(const std::string& folder, const json& canonical,
                                                       const json& raw_definition, const std::string& algorithm,
                                                       const std::string& name, const std::vector<ParameterSet>& sets,
                                                       const std::vector<StoredScene>& scenes,
                                                       const std::vector<StoredScan>& scans,
                                                       const std::vector<std::string>& score_names, int jobs) {
  std::error_code ec;
  const bool folder_existed = fs::exists(folder);
  fs::create_directories(folder, ec);
  if (ec) throw IoError(folder, "", "cannot create the output folder: " + ec.message());
  std::unique_ptr<ResultStore> st(new ResultStore);
  st->path_ = (fs::path(folder) / kFileName).string();
  st->score_count_ = score_names.size();
  const bool existed = fs::exists(st->path_);
  // A store this call creates is removed again (with its folder) when it cannot be completed,
  // e.g. on a full disk: no empty results.sqlite a later run would take for a results folder.
  try {
    st->db_ = openDb(st->path_, true);
    sqlite3* db = st->db_;
    const std::string& p = st->path_;
    exec(db, "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;", p);
    const std::string scan_list = scanListJson(scenes, scans).dump();
    bool has_meta = false;
    if (existed) {
      Stmt t(db, "SELECT count(*) FROM sqlite_master WHERE type='table' AND name='meta'", p);
      has_meta = t.step() && t.integer(0) > 0;
    }
    if (has_meta) {
      const std::string stored = meta(db, "canonical_definition", p);
      if (stored != canonical.dump())
        throw Error(folder, "definition",
                    "this results folder belongs to a different experiment ('" + meta(db, "name", p) +
                        "'); use another --out folder, or delete it to start over");
      if (meta(db, "scan_list", p) != scan_list)
        throw Error(folder, "scenes",
                    "the scenes of the definition now resolve to other scans than when the sweep started; use another "
                    "--out folder");
    } else {
      exec(db, R"(
        BEGIN;
        CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);
        CREATE TABLE sets(id INTEGER PRIMARY KEY, name TEXT, params TEXT);
        CREATE TABLE scenes(id INTEGER PRIMARY KEY, name TEXT, grp TEXT, path TEXT);
        CREATE TABLE scans(id INTEGER PRIMARY KEY, scene_id INTEGER, scan_index INTEGER, source TEXT);
        CREATE TABLE scores(id INTEGER PRIMARY KEY, name TEXT);
        CREATE TABLE runs(id INTEGER PRIMARY KEY AUTOINCREMENT, started TEXT, version TEXT, jobs INTEGER);
        CREATE TABLE results(set_id INTEGER, scan_id INTEGER, run_id INTEGER, segments INTEGER, objects INTEGER,
                             total_ms REAL, timings TEXT, error TEXT, PRIMARY KEY(set_id, scan_id));
        CREATE TABLE result_scores(set_id INTEGER, scan_id INTEGER, score_id INTEGER, value REAL,
                                   PRIMARY KEY(set_id, scan_id, score_id));
      )", p);
      {
        const std::vector<std::pair<std::string, std::string>> kv = {
            {"canonical_definition", canonical.dump()}, {"definition", raw_definition.dump(2)},
            {"algorithm", algorithm}, {"name", name}, {"version", RASOR_VERSION}, {"created", nowIso()},
            {"scan_list", scan_list}, {"format", "1"}};
        for (const auto& [k, v] : kv) {
          Stmt s(db, "INSERT INTO meta VALUES(?, ?)", p);
          s.bind(1, k).bind(2, v).run();
        }
      }
      for (std::size_t i = 0; i < sets.size(); ++i) {
        Stmt s(db, "INSERT INTO sets VALUES(?, ?, ?)", p);
        s.bind(1, static_cast<long long>(i)).bind(2, sets[i].name()).bind(3, sets[i].toJson().dump()).run();
      }
      for (std::size_t i = 0; i < scenes.size(); ++i) {
        Stmt s(db, "INSERT INTO scenes VALUES(?, ?, ?, ?)", p);
        s.bind(1, static_cast<long long>(i)).bind(2, scenes[i].name).bind(3, scenes[i].group).bind(4, scenes[i].path).run();
      }
      for (std::size_t i = 0; i < scans.size(); ++i) {
        Stmt s(db, "INSERT INTO scans VALUES(?, ?, ?, ?)", p);
        s.bind(1, static_cast<long long>(i)).bind(2, static_cast<long long>(scans[i].scene))
            .bind(3, static_cast<long long>(scans[i].scan_index)).bind(4, scans[i].source).run();
      }
      for (std::size_t i = 0; i < score_names.size(); ++i) {
        Stmt s(db, "INSERT INTO scores VALUES(?, ?)", p);
        s.bind(1, static_cast<long long>(i)).bind(2, score_names[i]).run();
      }
      exec(db, "COMMIT;", p);
    }
    Stmt r(db, "INSERT INTO runs(started, version, jobs) VALUES(?, ?, ?)", p);
    r.bind(1, nowIso()).bind(2, std::string(RASOR_VERSION)).bind(3, static_cast<long long>(jobs)).run();
    st->run_ = sqlite3_last_insert_rowid(db);
  } catch (...) {
    if (!existed) {
      st.reset();  // closes the database before its files go
      for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove((fs::path(folder) / kFileName).string() + suffix, ec);
      if (!folder_existed) fs::remove(folder, ec);  // only if empty
    }
    throw;
  }
  return st;
}

ResultStore::~ResultStore() {
  if (db_) sqlite3_close(db_);
}

std::set<std::pair<std::size_t, std::size_t>> ResultStore::finished() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::set<std::pair<std::size_t, std::size_t>> out;
  Stmt s(db_, "SELECT set_id, scan_id FROM results", path_);
  while (s.step()) out.emplace(static_cast<std::size_t>(s.integer(0)), static_cast<std::size_t>(s.integer(1)));
  return out;
}

void ResultStore::add(const ExperimentResult& r) {
  json timings = json::array();
  for (const auto& t : r.timings) timings.push_back({t.stage, t.ms});
  const std::string timings_text = timings.dump();
  std::lock_guard<std::mutex> lock(mutex_);
  exec(db_, "BEGIN IMMEDIATE;", path_);
  try {
    Stmt s(db_, "INSERT INTO results VALUES(?, ?, ?, ?, ?, ?, ?, ?)", path_);
    s.bind(1, static_cast<long long>(r.set)).bind(2, static_cast<long long>(r.scan)).bind(3, run_)
        .bind(4, static_cast<long long>(r.segments)).bind(5, static_cast<long long>(r.objects)).bind(6, r.total_ms)
        .bind(7, timings_text).bind(8, r.error).run();
    for (std::size_t k = 0; k < r.scores.size() && k < score_count_; ++k) {
      Stmt v(db_, "INSERT INTO result_scores VALUES(?, ?, ?, ?)", path_);
      v.bind(1, static_cast<long long>(r.set)).bind(2, static_cast<long long>(r.scan))
          .bind(3, static_cast<long long>(k)).bind(4, r.scores[k]).run();
    }
    exec(db_, "COMMIT;", path_);
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK;", nullptr, nullptr, nullptr);
    throw;
  }
}

StoredSweep ResultStore::load(const std::string& folder) {
  const std::string path = (fs::path(folder) / kFileName).string();
  if (!fs::exists(path)) throw IoError(folder, "", std::string("not a results folder: no ") + kFileName);
  sqlite3* db = openDb(path, false);
  struct Closer {
    sqlite3* db;
    ~Closer() { sqlite3_close(db); }
  } closer{db};
  StoredSweep out;
  out.folder = folder;
  out.algorithm = meta(db, "algorithm", path);
  out.name = meta(db, "name", path);
  out.version = meta(db, "version", path);
  const std::string definition = meta(db, "definition", path);
  try {
    out.definition = parseJson(definition, path);
  } catch (const FormatError&) {
    throw FormatError(path, "meta.definition", "stored definition is not valid JSON");
  }
  const Segmenter& seg = segmenterNamedIn(out.algorithm, path);
  {
    Stmt s(db, "SELECT id, name, params FROM sets ORDER BY id", path);
    while (s.step()) {
      json j;
      try {
        j = parseJson(s.text(2), path);
      } catch (const FormatError&) {
        throw FormatError(path, "sets.params", "parameter set " + s.text(1) + " is not valid JSON");
      }
      out.sets.push_back(ParameterSet::fromJson(j, out.algorithm, seg.schema(), path + ": set " + s.text(1)));
    }
  }
  {
    Stmt s(db, "SELECT name, grp, path FROM scenes ORDER BY id", path);
    while (s.step()) out.scenes.push_back({s.text(0), s.text(1), s.text(2)});
  }
  {
    Stmt s(db, "SELECT scene_id, scan_index, source FROM scans ORDER BY id", path);
    while (s.step())
      out.scans.push_back({static_cast<std::size_t>(s.integer(0)), static_cast<std::size_t>(s.integer(1)), s.text(2)});
  }
  {
    Stmt s(db, "SELECT name FROM scores ORDER BY id", path);
    while (s.step()) out.score_names.push_back(s.text(0));
  }
  {
    Stmt s(db, "SELECT count(*) FROM runs", path);
    if (s.step()) out.runs = static_cast<std::size_t>(s.integer(0));
  }
  {
    Stmt s(db,
           "SELECT set_id, scan_id, run_id, segments, objects, total_ms, timings, error FROM results "
           "ORDER BY set_id, scan_id",
           path);
    while (s.step()) {
      ExperimentResult r;
      r.set = static_cast<std::size_t>(s.integer(0));
      r.scan = static_cast<std::size_t>(s.integer(1));
      r.run = s.integer(2);
      r.segments = static_cast<int>(s.integer(3));
      r.objects = static_cast<int>(s.integer(4));
      r.total_ms = s.real(5);
      json t;
      try {
        t = parseJson(s.text(6), path);
      } catch (const FormatError&) {
        // timings are informational only: damaged ones are left out
      }
      if (t.is_array())
        for (const auto& e : t)
          if (e.is_array() && e.size() == 2) r.timings.push_back({e[0].get<std::string>(), e[1].get<double>()});
      r.error = s.text(7);
      r.scores.assign(out.score_names.size(), NAN);
      if (r.set >= out.sets.size() || r.scan >= out.scans.size())
        throw FormatError(path, "results", "result refers to an unknown set or scan");
      out.results.push_back(std::move(r));
    }
  }
  {
    // Results are ordered by (set, scan), so a binary search finds each score's row.
    Stmt s(db, "SELECT set_id, scan_id, score_id, value FROM result_scores", path);
    while (s.step()) {
      const std::pair<std::size_t, std::size_t> key{static_cast<std::size_t>(s.integer(0)), static_cast<std::size_t>(s.integer(1))};
      auto it = std::lower_bound(out.results.begin(), out.results.end(), key, [](const ExperimentResult& r, const auto& k) {
        return std::make_pair(r.set, r.scan) < k;
      });
      const auto score = static_cast<std::size_t>(s.integer(2));
      if (it != out.results.end() && it->set == key.first && it->scan == key.second && score < it->scores.size())
        it->scores[score] = s.real(3);
    }
  }
  return out;
}

}  // namespace rasor
