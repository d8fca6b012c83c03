#include "sqlite_db.h"

#include <algorithm>
#include <utility>

#include "oe3d/core/error.h"

namespace oe3d::memory::detail {

Database::Database(const std::filesystem::path& path, bool read_only, bool create, int timeout_ms,
                   const std::string& vfs)
    : path_(path), timeout_ms_(timeout_ms), vfs_(vfs) {
    if (!vfs.empty() && sqlite3_vfs_find(vfs.c_str()) == nullptr) {
        throw InvalidArgument(path.string() + ": no SQLite VFS named '" + vfs + "'");
    }
    int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
    if (create && !read_only) flags |= SQLITE_OPEN_CREATE;
    flags |= SQLITE_OPEN_NOMUTEX;
    const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, vfs.empty() ? nullptr : vfs.c_str());
    if (rc != SQLITE_OK) {
        const std::string message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
        sqlite3_close(db_);
        db_ = nullptr;
        throw IoError(path.string() + ": cannot open: " + message);
    }
    sqlite3_extended_result_codes(db_, 1);
    sqlite3_busy_timeout(db_, timeout_ms);
}

Database::~Database() {
    if (db_) sqlite3_close_v2(db_);
}

Database::Database(Database&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)),
      path_(std::move(other.path_)),
      timeout_ms_(other.timeout_ms_),
      vfs_(std::move(other.vfs_)) {}

Database& Database::operator=(Database&& other) noexcept {
    if (this != &other) {
        if (db_) sqlite3_close_v2(db_);
        db_ = std::exchange(other.db_, nullptr);
        path_ = std::move(other.path_);
        timeout_ms_ = other.timeout_ms_;
        vfs_ = std::move(other.vfs_);
    }
    return *this;
}

void Database::Fail(int code, std::string_view what) const {
    const std::string message = path_.string() + ": " + std::string(what) + ": " +
                                (db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(code));
    if (code == SQLITE_READONLY_ROLLBACK) {
        throw HotJournal(path_.string() +
                         ": a change was interrupted and its journal is left to roll back, "
                         "which needs write access to the file and its folder");
    }
    switch (code & 0xff) {
        case SQLITE_BUSY:
        case SQLITE_LOCKED:
            throw BusyError(path_.string() + ": busy: another process holds the memory (waited " +
                            std::to_string(timeout_ms_ / 1000.0).substr(0, 4) +
                            " s; try again or raise --timeout)");
        case SQLITE_CORRUPT:
        case SQLITE_NOTADB:
            throw FormatError(path_.string() + ": corrupted memory file: " +
                              (db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(code)));
        default:
            throw IoError(message);
    }
}

void Database::Exec(const std::string& sql) {
    char* error = nullptr;
    const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error);
    if (error) sqlite3_free(error);
    if (rc != SQLITE_OK) {
        // The statement's first word names the step (the schema's text starts with a newline).
        const auto start = std::min(sql.find_first_not_of(" \n\t"), sql.size());
        Fail(rc, sql.substr(start, sql.find_first_of(" \n;", start) - start));
    }
}

Statement Database::Prepare(const std::string& sql) { return Statement(*this, sql); }

std::int64_t Database::LastInsertId() const { return sqlite3_last_insert_rowid(db_); }

int Database::Changes() const { return sqlite3_changes(db_); }

std::vector<std::uint8_t> Database::ReadBlob(const char* table, const char* column,
                                             std::int64_t rowid, int max_bytes) {
    sqlite3_blob* blob = nullptr;
    int rc = sqlite3_blob_open(db_, "main", table, column, rowid, 0, &blob);
    if (rc != SQLITE_OK) {
        sqlite3_blob_close(blob);
        Fail(rc, "blob open");
    }
    std::vector<std::uint8_t> bytes(
        static_cast<std::size_t>(std::min(max_bytes, sqlite3_blob_bytes(blob))));
    rc = sqlite3_blob_read(blob, bytes.data(), static_cast<int>(bytes.size()), 0);
    sqlite3_blob_close(blob);
    if (rc != SQLITE_OK) Fail(rc, "blob read");
    return bytes;
}

BlobReader::~BlobReader() {
    if (blob_ != nullptr) sqlite3_blob_close(blob_);
}

void BlobReader::ReadInto(std::int64_t rowid, std::span<std::uint8_t> out, std::string_view what) {
    const int rc = blob_ == nullptr
                       ? sqlite3_blob_open(db_->handle(), "main", table_, column_, rowid, 0, &blob_)
                       : sqlite3_blob_reopen(blob_, rowid);
    if (rc != SQLITE_OK) {
        // A failed open may leave a handle to close; a failed reopen leaves it aborted.
        sqlite3_blob_close(blob_);
        blob_ = nullptr;
        if (rc == SQLITE_ERROR) {
            throw FormatError(db_->path().string() +
                              ": corrupted memory file: " + std::string(what) + " is missing");
        }
        db_->Fail(rc, "blob open");
    }
    if (static_cast<std::size_t>(sqlite3_blob_bytes(blob_)) != out.size()) {
        throw FormatError(db_->path().string() + ": corrupted memory file: " + std::string(what) +
                          " has the wrong length");
    }
    if (const int read = sqlite3_blob_read(blob_, out.data(), static_cast<int>(out.size()), 0);
        read != SQLITE_OK) {
        db_->Fail(read, "blob read");
    }
}

Statement::Statement(const Database& db, const std::string& sql) : db_(&db) {
    const int rc =
        sqlite3_prepare_v2(db.handle(), sql.c_str(), static_cast<int>(sql.size()), &stmt_, nullptr);
    if (rc != SQLITE_OK) db.Fail(rc, "prepare");
}

Statement::~Statement() {
    if (stmt_) sqlite3_finalize(stmt_);
}

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_), stmt_(std::exchange(other.stmt_, nullptr)) {}

Statement& Statement::Bind(int index, std::int64_t value) {
    const int rc = sqlite3_bind_int64(stmt_, index, value);
    if (rc != SQLITE_OK) db_->Fail(rc, "bind");
    return *this;
}

Statement& Statement::Bind(int index, std::string_view text) {
    const int rc =
        sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
    if (rc != SQLITE_OK) db_->Fail(rc, "bind");
    return *this;
}

Statement& Statement::Bind(int index, std::span<const std::uint8_t> blob) {
    static const std::uint8_t kEmpty = 0;
    const void* data = blob.empty() ? &kEmpty : blob.data();
    const int rc = sqlite3_bind_blob64(stmt_, index, data, blob.size(), SQLITE_TRANSIENT);
    if (rc != SQLITE_OK) db_->Fail(rc, "bind");
    return *this;
}

bool Statement::Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    sqlite3_reset(stmt_);
    db_->Fail(rc, "step");
}

void Statement::Run() {
    while (Step()) {
    }
    Reset();
}

void Statement::Reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
}

std::int64_t Statement::Int(int column) const { return sqlite3_column_int64(stmt_, column); }

std::string Statement::Text(int column) const {
    const auto* text = sqlite3_column_text(stmt_, column);
    const int n = sqlite3_column_bytes(stmt_, column);
    return text ? std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(n))
                : std::string();
}

std::span<const std::uint8_t> Statement::BlobView(int column) const {
    const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, column));
    const int n = sqlite3_column_bytes(stmt_, column);
    if (!data || n <= 0) return {};
    return {data, static_cast<std::size_t>(n)};
}

std::vector<std::uint8_t> Statement::Blob(int column) const {
    const auto view = BlobView(column);
    return {view.begin(), view.end()};
}

bool Statement::IsNull(int column) const {
    return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

}  // namespace oe3d::memory::detail
