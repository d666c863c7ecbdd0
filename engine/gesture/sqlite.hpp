#pragma once
// Thin RAII wrappers over the SQLite C API, private to the gesture module: a connection,
// prepared statements and a transaction guard that rolls back unless committed.
#include <sqlite3.h>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "deixis/core/error.hpp"

namespace dx::sql {

class Connection {
 public:
  Connection() = default;
  explicit Connection(sqlite3* db) : db_(db) {}
  Connection(Connection&& other) noexcept : db_(other.db_) { other.db_ = nullptr; }
  Connection& operator=(Connection&& other) noexcept;
  ~Connection();
  sqlite3* get() const { return db_; }
  std::string last_error() const { return db_ ? sqlite3_errmsg(db_) : "no database"; }
  // The primary result code of the last failure (SQLITE_FULL, SQLITE_IOERR, ...).
  int error_code() const { return db_ ? sqlite3_errcode(db_) & 0xff : SQLITE_OK; }
  // The last failure was a lock held by another connection (after the busy timeout).
  bool busy() const { return error_code() == SQLITE_BUSY || error_code() == SQLITE_LOCKED; }
  // Runs SQL without results (may hold several statements).
  Status exec(const char* sql) const;

 private:
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  static Result<Statement> prepare(const Connection& db, std::string_view sql);
  Statement(Statement&& other) noexcept : db_(other.db_), stmt_(other.stmt_) { other.stmt_ = nullptr; }
  Statement& operator=(Statement&&) = delete;
  ~Statement() { sqlite3_finalize(stmt_); }

  // Binds by 1-based index.
  Statement& bind(int index, int64_t value);
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view text);
  Statement& bind_blob(int index, const void* data, size_t bytes);
  // One step: true with a row, false when done; an error on failure.
  Result<bool> step();
  // Runs to completion (INSERT/UPDATE/DELETE).
  Status run();
  void reset() { sqlite3_reset(stmt_); sqlite3_clear_bindings(stmt_); }

  int64_t integer(int column) const { return sqlite3_column_int64(stmt_, column); }
  double real(int column) const { return sqlite3_column_double(stmt_, column); }
  std::string text(int column) const;
  std::span<const uint8_t> blob(int column) const;

 private:
  Statement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN IMMEDIATE on construction (begin() reports failure), ROLLBACK on destruction unless
// commit() succeeded: every early return and every exception leaves the file unchanged.
class Transaction {
 public:
  explicit Transaction(const Connection& db) : db_(db) {}
  Transaction(const Transaction&) = delete;
  ~Transaction();
  Status begin();
  // BEGIN DEFERRED: a consistent snapshot for several reads (also on a read-only connection).
  Status begin_read();
  Status commit();

 private:
  const Connection& db_;
  bool open_ = false;
};

}  // namespace dx::sql
