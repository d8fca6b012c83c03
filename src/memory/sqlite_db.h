// A thin RAII layer over the SQLite C API for the memory module (private to src/memory).
//
// Every SQLite failure becomes one of oe3d's errors, naming the file: SQLITE_BUSY/LOCKED ->
// BusyError, SQLITE_CORRUPT/NOTADB -> FormatError, SQLITE_READONLY_ROLLBACK -> HotJournal (an
// IoError), everything else -> IoError.
//
// Threading: a Database is one connection; use it from one thread at a time.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "oe3d/core/error.h"

namespace oe3d::memory::detail {

class Statement;

// A read-only connection found a hot journal: a writer died mid-commit and the journal beside
// the file must be rolled back, which needs write access (Store::RollBackHotJournal).
class HotJournal : public IoError {
  public:
    using IoError::IoError;
};

class Database {
  public:
    // Opens an existing file (never creates one unless `create`); `read_only` opens it so.
    // `vfs`: the SQLite VFS by name (empty: the default); an unknown one is InvalidArgument.
    Database(const std::filesystem::path& path, bool read_only, bool create, int timeout_ms,
             const std::string& vfs = {});
    ~Database();
    Database(Database&& other) noexcept;
    Database& operator=(Database&& other) noexcept;
    Database(const Database&) = delete;
    Database& operator=(const Database&) = delete;

    void Exec(const std::string& sql);
    Statement Prepare(const std::string& sql);
    std::int64_t LastInsertId() const;
    // The blob in `table`.`column` of row `rowid`, or its first `max_bytes` bytes, read by
    // incremental blob I/O straight into the result (no intermediate copy; the rest of the blob
    // is not read).
    std::vector<std::uint8_t> ReadBlob(const char* table, const char* column, std::int64_t rowid,
                                       int max_bytes = std::numeric_limits<int>::max());
    int Changes() const;
    // Throws the oe3d error matching SQLite result `code` (with `what` describing the step).
    [[noreturn]] void Fail(int code, std::string_view what) const;

    sqlite3* handle() const { return db_; }
    const std::filesystem::path& path() const { return path_; }
    int timeout_ms() const { return timeout_ms_; }
    const std::string& vfs() const { return vfs_; }

  private:
    sqlite3* db_ = nullptr;
    std::filesystem::path path_;
    int timeout_ms_ = 0;
    std::string vfs_;
};

// Reads whole blobs of one column, row after row, through one incremental-blob handle: the
// first row opens it, the next ones move it (sqlite3_blob_reopen), so no statement is compiled
// per row as sqlite3_blob_open does (a recognition at 10,000 instances reads ~280 chunks).
// Close (or destroy) it before the transaction ends.
class BlobReader {
  public:
    BlobReader(Database& db, const char* table, const char* column)
        : db_(&db), table_(table), column_(column) {}
    ~BlobReader();
    BlobReader(const BlobReader&) = delete;
    BlobReader& operator=(const BlobReader&) = delete;
    // Reads the blob of row `rowid` into `out`, which must be exactly its size (FormatError
    // naming `what` otherwise; a missing row too).
    void ReadInto(std::int64_t rowid, std::span<std::uint8_t> out, std::string_view what);

  private:
    Database* db_;
    const char* table_;
    const char* column_;
    sqlite3_blob* blob_ = nullptr;
};

class Statement {
  public:
    Statement(const Database& db, const std::string& sql);
    ~Statement();
    Statement(Statement&& other) noexcept;
    Statement& operator=(Statement&&) = delete;
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;

    // Binds by 1-based index.
    Statement& Bind(int index, std::int64_t value);
    Statement& Bind(int index, std::string_view text);
    Statement& Bind(int index, std::span<const std::uint8_t> blob);
    // True while a row is available; false when done.
    bool Step();
    // Runs a statement that returns no rows.
    void Run();
    void Reset();

    std::int64_t Int(int column) const;
    std::string Text(int column) const;
    std::vector<std::uint8_t> Blob(int column) const;
    std::span<const std::uint8_t> BlobView(int column) const;  // valid until the next Step
    bool IsNull(int column) const;

  private:
    const Database* db_;
    sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace oe3d::memory::detail
