#include "tools/bench/results_db.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "agents/config_node.hpp"
#include "tools/runs/output_folder.hpp"
#include "tools/runs/outputs.hpp"
#include "tools/runs/run_folder.hpp"
#include "tools/runs/signal_cleanup.hpp"

namespace quadplan {
namespace fs = std::filesystem;
using ompl::column_name;
using ompl::experiment_of;
using ompl::outcome_enum;
using ompl::settings_text;
namespace {

// ---- SQLite ---------------------------------------------------------------------------------

// How long a command waits for another writer's transaction (ms) before it gives up.
constexpr int kBusyMs = 60000;

[[noreturn]] void fail(sqlite3* db, const fs::path& file, const std::string& message) {
  const int code = sqlite3_errcode(db);
  if (code == SQLITE_BUSY || code == SQLITE_LOCKED) {
    throw InputError(file.string() + ": locked by another writer for " +
                     std::to_string(kBusyMs / 1000) + " s; nothing was added (try again)");
  }
  throw std::runtime_error(file.string() + ": " + message);
}

class Db {
 public:
  Db(const fs::path& file, int flags) : file_(file) {
    if (sqlite3_open_v2(file.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      throw std::runtime_error(file.string() + ": cannot open: " + message);
    }
    sqlite3_busy_timeout(db_, kBusyMs);
  }
  ~Db() { sqlite3_close(db_); }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  void exec(const std::string& sql) {
    char* error = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
      const std::string message = error ? error : sqlite3_errmsg(db_);
      sqlite3_free(error);
      fail(db_, file_, message);
    }
  }
  sqlite3* get() { return db_; }
  const fs::path& file() const { return file_; }

 private:
  fs::path file_;
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  Statement(Db& db, const std::string& sql) : db_(db) {
    if (sqlite3_prepare_v2(db.get(), sql.c_str(), -1, &s_, nullptr) != SQLITE_OK) {
      fail(db.get(), db.file(), sqlite3_errmsg(db.get()));
    }
  }
  ~Statement() { sqlite3_finalize(s_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& v) {
    sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind(int i, double v) {
    sqlite3_bind_double(s_, i, v);
    return *this;
  }
  Statement& bind(int i, long long v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  Statement& bind_null(int i) {
    sqlite3_bind_null(s_, i);
    return *this;
  }
  // Steps once; true when a row came back.
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) fail(db_.get(), db_.file(), sqlite3_errmsg(db_.get()));
    return false;
  }
  void reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  long long integer(int column) { return sqlite3_column_int64(s_, column); }
  std::string text(int column) {
    const auto* t = sqlite3_column_text(s_, column);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

 private:
  Db& db_;
  sqlite3_stmt* s_ = nullptr;
};

// OMPL's tables (as ompl_benchmark_statistics.py creates them), created where missing.
constexpr char kSchema[] = R"(
CREATE TABLE IF NOT EXISTS experiments
  (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512), totaltime REAL, timelimit REAL,
   memorylimit REAL, runcount INTEGER, version VARCHAR(128), hostname VARCHAR(1024),
   cpuinfo TEXT, date DATETIME, seed VARCHAR(24), setup TEXT);
CREATE TABLE IF NOT EXISTS plannerConfigs
  (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT);
CREATE TABLE IF NOT EXISTS enums
  (name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value));
CREATE TABLE IF NOT EXISTS runs
  (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER,
   FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
   FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
CREATE TABLE IF NOT EXISTS progress
  (runid INTEGER, time REAL, PRIMARY KEY (runid, time),
   FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE);
)";

std::set<std::string> columns_of(Db& db, const std::string& table) {
  Statement s(db, "SELECT name FROM pragma_table_info(?)");
  s.bind(1, table);
  std::set<std::string> names;
  while (s.step()) names.insert(s.text(0));
  return names;
}

// An existing file must be an SQLite database with OMPL's tables, or one with no tables at all.
void check_existing(Db& db) {
  std::set<std::string> tables;
  try {
    Statement s(db, "SELECT name FROM sqlite_master WHERE type = 'table'");
    while (s.step()) tables.insert(s.text(0));
  } catch (const std::runtime_error& e) {
    throw InputError(db.file().string() + ": not an SQLite database (" + sqlite3_errmsg(db.get()) +
                     "); quadplan db appends only to OMPL's");
  }
  if (tables.empty()) return;
  const std::map<std::string, std::vector<std::string>> needed = {
      {"experiments",
       {"id", "name", "totaltime", "timelimit", "memorylimit", "runcount", "version", "hostname",
        "cpuinfo", "date", "seed", "setup"}},
      {"plannerConfigs", {"id", "name", "settings"}},
      {"runs", {"id", "experimentid", "plannerid"}}};
  for (const auto& [table, columns] : needed) {
    if (!tables.count(table)) {
      throw InputError(db.file().string() + ": not OMPL's benchmark database (no table " + table +
                       "); refusing to add to it");
    }
    const std::set<std::string> have = columns_of(db, table);
    for (const std::string& c : columns) {
      if (!have.count(c)) {
        throw InputError(db.file().string() + ": not OMPL's benchmark database (table " + table +
                         " has no column " + c + "); refusing to add to it");
      }
    }
  }
}

// A column of `table`, added as OMPL's reader adds it (ALTER TABLE ... ADD name TYPE) when it
// is missing.
void ensure_column(Db& db, const std::string& table, const std::string& name,
                   const std::string& type) {
  if (!columns_of(db, table).count(name)) {
    db.exec("ALTER TABLE " + table + " ADD COLUMN \"" + name + "\" " + type);
  }
}

// Binds a log value as OMPL's reader does: the text itself, or NULL for "", "nan" and "inf".
void bind_value(Statement& s, int at, const std::string& value) {
  if (value.empty() || value == "nan" || value == "inf") {
    s.bind_null(at);
  } else {
    s.bind(at, value);
  }
}

// Adds one experiment as OMPL's reader adds it from the experiment's log, the same texts bound
// to the same columns; false when the database holds it already (same name, date, host, setup,
// total time and experiment properties): appending a folder twice does not count its episodes
// twice, and a plain bench is not taken for a sweep's point of the same setup.
bool insert_experiment(Db& db, const ompl::Experiment& x) {
  for (const ompl::Property& p : x.properties) ensure_column(db, "experiments", p.name, p.type);
  {
    static const std::set<std::string> standard = {
        "id",      "name",     "totaltime", "timelimit", "memorylimit", "runcount",
        "version", "hostname", "cpuinfo",   "date",      "seed",        "setup"};
    std::string sql =
        "SELECT COUNT(*) FROM experiments WHERE name = ? AND date = ? AND hostname = ? AND "
        "setup = ? AND totaltime = ?";
    // Every property column the table has: this experiment's value (compared under the
    // column's affinity, as stored), or NULL where it has none.
    std::vector<const std::string*> values;
    for (const std::string& column : columns_of(db, "experiments")) {
      if (standard.count(column)) continue;
      sql += " AND \"" + column + "\" IS ?";
      values.push_back(nullptr);
      for (const ompl::Property& p : x.properties) {
        if (p.name == column) values.back() = &p.value;
      }
    }
    Statement seen(db, sql);
    seen.bind(1, x.name).bind(2, x.date).bind(3, x.hostname).bind(4, x.setup);
    seen.bind(5, std::stod(x.total_time));
    for (std::size_t i = 0; i < values.size(); ++i) {
      const int at = 6 + static_cast<int>(i);
      if (values[i] == nullptr) {
        seen.bind_null(at);
      } else {
        seen.bind(at, *values[i]);
      }
    }
    seen.step();
    if (seen.integer(0) > 0) return false;
  }
  std::string columns =
                  "name, totaltime, timelimit, memorylimit, runcount, version, hostname, "
                  "cpuinfo, date, seed, setup",
              marks = "?,?,?,?,?,?,?,?,?,?,?";
  for (const ompl::Property& p : x.properties) {
    columns += ", \"" + p.name + "\"";
    marks += ",?";
  }
  Statement e(db, "INSERT INTO experiments (" + columns + ") VALUES (" + marks + ")");
  // The script converts these five with float() and int(); the rest it binds as text.
  e.bind(1, x.name).bind(2, std::stod(x.total_time)).bind(3, std::stod(x.time_limit));
  e.bind(4, std::stod(x.memory_limit)).bind(5, std::stoll(x.run_count));
  e.bind(6, x.stored_version()).bind(7, x.hostname).bind(8, x.cpuinfo).bind(9, x.date);
  e.bind(10, x.seed).bind(11, x.setup);
  for (std::size_t i = 0; i < x.properties.size(); ++i) {
    e.bind(12 + static_cast<int>(i), x.properties[i].value);
  }
  e.step();
  const long long experiment = sqlite3_last_insert_rowid(db.get());

  std::string run_columns_sql, run_marks;
  for (const RunColumn& c : run_columns()) {
    run_columns_sql += ", \"" + column_name(c) + "\"";
    run_marks += ",?";
  }
  Statement run(db, "INSERT INTO runs (experimentid, plannerid" + run_columns_sql +
                        ") VALUES (?,?" + run_marks + ")");
  for (const ompl::PlannerRuns& p : x.planners) {
    const std::string settings = settings_text(p);
    long long planner = 0;
    Statement find(db, "SELECT id FROM plannerConfigs WHERE name = ? AND settings = ?");
    find.bind(1, p.name).bind(2, settings);
    if (find.step()) {
      planner = find.integer(0);
    } else {
      Statement add(db, "INSERT INTO plannerConfigs (name, settings) VALUES (?, ?)");
      add.bind(1, p.name).bind(2, settings);
      add.step();
      planner = sqlite3_last_insert_rowid(db.get());
    }
    for (const std::vector<std::string>& values : p.runs) {
      run.reset();
      run.bind(1, experiment).bind(2, planner);
      for (std::size_t i = 0; i < values.size(); ++i) {
        bind_value(run, static_cast<int>(i) + 3, values[i]);
      }
      run.step();
    }
  }
  return true;
}

void write_db(Db& db, const std::vector<BenchData>& inputs, int& added, int& skipped) {
  db.exec("PRAGMA foreign_keys = ON; BEGIN IMMEDIATE");
  try {
    db.exec(kSchema);
    // A database from OMPL's script (or an older quadplan) may lack run columns: added as the
    // script adds them.
    for (const RunColumn& c : run_columns()) ensure_column(db, "runs", column_name(c), c.type);
    // The outcome enum, unless the database names it already (as the script does).
    const std::vector<std::string> outcomes = outcome_enum();
    Statement known(db, "SELECT COUNT(*) FROM enums WHERE name = ?");
    known.bind(1, outcomes[0]);
    known.step();
    if (known.integer(0) == 0) {
      Statement e(db, "INSERT INTO enums (name, value, description) VALUES (?, ?, ?)");
      for (std::size_t i = 1; i < outcomes.size(); ++i) {
        e.reset();
        e.bind(1, outcomes[0]).bind(2, static_cast<long long>(i - 1)).bind(3, outcomes[i]);
        e.step();
      }
    }
    for (const BenchData& bench : inputs) {
      for (const BenchPointData& point : bench.points) {
        (insert_experiment(db, experiment_of(bench, point)) ? added : skipped) += 1;
      }
    }
    db.exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db.get(), "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

}  // namespace

CLI::App* add_db_command(CLI::App& app, DbArgs& args) {
  CLI::App* db = app.add_subcommand(
      "db",
      "write or append run and bench folders to an SQLite database in OMPL's benchmark "
      "schema (Planner Arena)");
  db->add_option("--out", args.out, "the database file (created, or appended to)")->required();
  db->add_option("dirs", args.dirs, "run or bench folders")->required();
  return db;
}

CLI::App* add_export_command(CLI::App& app, ExportArgs& args) {
  CLI::App* e = app.add_subcommand("export", "a bench in another tool's format");
  e->add_option("bench", args.bench, "the bench folder")->required();
  e->add_flag("--ompl-log", args.ompl_log,
              "OMPL's benchmark log format, one file per experiment (the only format so far)")
      ->required();
  e->add_option("--out", args.out, "output folder (default out/<scenario name>-ompl-log)");
  e->add_flag("--force", args.force, "replace a non-empty output folder that quadplan wrote");
  return e;
}

namespace {

// Appends to the existing database `file` under SQLite's lock (BEGIN IMMEDIATE, waiting up to
// kBusyMs for another writer): concurrent commands each add theirs.
void append_db(const fs::path& file, const std::string& given, const std::vector<BenchData>& inputs,
               int& added, int& skipped) {
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(file, ec))) {
    throw InputError(given + ": not a regular file (a database file is created or appended to)");
  }
  Db db(file, SQLITE_OPEN_READWRITE);
  check_existing(db);
  write_db(db, inputs, added, skipped);
}

// Builds a new database in a file of this process's own beside `file` (mkstemps: a name no one
// else has, so nothing of anyone else's is ever removed) and moves it into place only while the
// name is free (RENAME_NOREPLACE, or link(2), never replace): whole or not at all. False when
// another command created `file` meanwhile: nothing is left behind, and the caller appends.
bool create_db(const fs::path& file, const std::vector<BenchData>& inputs, int& added,
               int& skipped) {
  std::string pattern =
      (file.parent_path() / ("." + file.filename().string() + ".XXXXXX.partial")).string();
  const int fd = ::mkstemps(pattern.data(), static_cast<int>(std::strlen(".partial")));
  if (fd < 0) {
    throw std::runtime_error(pattern + ": cannot create: " + std::strerror(errno));
  }
  // mkstemps makes it 0600; a database gets the usual mode, as a plain create would.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  ::close(fd);
  const fs::path temp = pattern;
  RemovedOnSignal cleanup(temp), journal(temp.string() + "-journal");
  std::error_code ec;
  try {
    {
      Db db(temp, SQLITE_OPEN_READWRITE);
      write_db(db, inputs, added, skipped);
    }
    int moved = ::renameat2(AT_FDCWD, temp.c_str(), AT_FDCWD, file.c_str(), RENAME_NOREPLACE);
    if (moved != 0 && (errno == EINVAL || errno == ENOSYS)) {
      moved = ::link(temp.c_str(), file.c_str());  // a file system without the flag
    }
    const int error = errno;
    fs::remove(temp, ec);
    if (moved != 0 && error == EEXIST) {
      added = skipped = 0;
      return false;
    }
    if (moved != 0) {
      throw std::runtime_error(file.string() + ": cannot create: " + std::strerror(error));
    }
  } catch (...) {
    fs::remove(temp, ec);
    throw;
  }
  return true;
}

}  // namespace

int command_db(const DbArgs& args) {
  std::vector<BenchData> inputs;
  for (const std::string& dir : args.dirs) inputs.push_back(read_results_folder(dir));
  const fs::path file = fs::absolute(args.out).lexically_normal();
  std::error_code ec;
  int added = 0, skipped = 0;
  if (fs::exists(fs::symlink_status(file, ec))) {
    append_db(file, args.out, inputs, added, skipped);
  } else {
    if (!fs::is_directory(file.parent_path(), ec)) {
      throw InputError(args.out + ": its folder does not exist");
    }
    // Created by another command while this one built its own: added to that one.
    if (!create_db(file, inputs, added, skipped)) append_db(file, args.out, inputs, added, skipped);
  }
  std::cout << "added " << added << " experiment" << (added == 1 ? "" : "s") << " to "
            << display_path(file);
  if (skipped > 0) std::cout << " (" << skipped << " already there, skipped)";
  std::cout << '\n';
  return 0;
}

int command_export(const ExportArgs& args) {
  const BenchData bench = read_results_folder(args.bench);
  OutputFolder out(
      args.out.empty() ? fs::path("out") / (bench.scenario + "-ompl-log") : fs::path(args.out),
      args.force);
  std::vector<std::string> names;
  for (const BenchPointData& point : bench.points) {
    const std::string name = (point.folder.empty() ? bench.scenario : point.folder) + ".log";
    write_file(out.staging() / name, ompl::log_text(experiment_of(bench, point)));
    names.push_back(name);
  }
  out.commit();
  std::cout << "wrote";
  for (const std::string& n : names) std::cout << ' ' << n;
  std::cout << " in " << display_path(out.path()) << "/\n";
  return 0;
}

}  // namespace quadplan
