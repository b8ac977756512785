// Sqlite: small RAII wrappers over SQLite's C API for the job store: a connection, a prepared
// statement and an IMMEDIATE transaction that rolls back unless committed. Every SQLite error
// becomes an InputError naming the database file and SQLite's message (the state directory is the
// user's: an unwritable or corrupt one is theirs to fix). Not thread-safe: one thread per object.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <string>

namespace vicinity::sqlite {

class Database {
 public:
  explicit Database(const std::string& path);  // opens or creates; WAL, busy_timeout, foreign keys
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  sqlite3* handle() const { return db_; }
  const std::string& path() const { return path_; }
  void exec(const std::string& sql);          // statements without results
  [[noreturn]] void fail(const std::string& what) const;
  int changes() const { return sqlite3_changes(db_); }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  Statement(Database& db, const char* sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Parameters are 1-based, as in SQLite.
  Statement& bind(int index, const std::string& value);
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, double value);
  Statement& bind_null(int index);
  bool step();  // true: a row is ready; false: done
  void run() { while (step()) {} }

  std::string text(int column) const;
  std::int64_t integer(int column) const { return sqlite3_column_int64(stmt_, column); }
  double real(int column) const { return sqlite3_column_double(stmt_, column); }
  std::optional<std::int64_t> optional_integer(int column) const;

 private:
  Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN IMMEDIATE (takes the write lock at once, so a read-then-write cannot be overtaken).
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();  // rolls back unless committed
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Database& db_;
  bool done_ = false;
};

}  // namespace vicinity::sqlite
