#pragma once

/// @file
/// A small RAII wrapper over SQLite: a connection, prepared statements with bound parameters
/// (values are never spliced into SQL text), and transactions that roll back unless committed.
/// Errors throw SqliteError with SQLite's message and the database file.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace adb::results {

/// An error of SQLite: "<file>: <what>: <SQLite's message>".
class SqliteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Database;

/// A prepared statement. Bind parameters by position (1-based), Step through the rows, read the
/// columns of the current row (0-based).
class Statement {
 public:
  Statement(Database& db, const char* sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int i, const std::string& v);
  Statement& Bind(int i, std::int64_t v);
  Statement& Bind(int i, double v);
  Statement& Bind(int i, std::optional<double> v);
  Statement& BindNull(int i);
  /// true while there is a row; false when done.
  bool Step();
  /// Runs a statement that returns no rows, then resets it for the next use.
  void Run();
  /// Resets the statement and clears its bindings.
  void Reset();

  bool IsNull(int col) const;
  std::string Text(int col) const;
  std::int64_t Int(int col) const;
  double Real(int col) const;
  std::optional<double> OptionalReal(int col) const;

 private:
  void Check(int rc, const char* what) const;
  Database* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

/// A connection to one database file.
class Database {
 public:
  /// Opens (creates when `create`) the database at `file`; busy waits up to 10 s for a lock.
  /// @throws SqliteError when it cannot be opened.
  explicit Database(const std::string& file, bool create = true, bool read_only = false);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  /// Runs SQL text that has no parameters (the schema, pragmas).
  void Exec(const char* sql);
  sqlite3* handle() { return db_; }
  const std::string& file() const { return file_; }
  [[noreturn]] void Fail(const char* what) const;

 private:
  sqlite3* db_ = nullptr;
  std::string file_;
};

/// BEGIN IMMEDIATE on construction; Commit() commits, destruction without it rolls back.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void Commit();

 private:
  Database* db_;
  bool done_ = false;
};

}  // namespace adb::results
