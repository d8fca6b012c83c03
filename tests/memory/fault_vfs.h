// A fault-injecting SQLite VFS for the tests (never linked into the library): "oe3d-faults"
// wraps SQLite's default VFS (unix) and makes the N-th file-system call that a fault can hit
// fail, for that call alone or from that call on, the way SQLite's own test VFSs do.
//
// The faults, and the calls each can hit (what the device would refuse):
//   kIoError   every call: open (SQLITE_CANTOPEN), read, write, sync, truncate, file size,
//              lock, unlock, reserved-lock check, delete, access (SQLITE_IOERR_<call>): a dying
//              SD card or a pulled USB stick;
//   kDiskFull  writes (SQLITE_FULL): the disk filled up;
//   kReadOnly  what a read-only file system refuses (the kernel's errors=remount-ro after a
//              device error): an open for writing falls back to read-only as the unix VFS
//              falls back on EROFS (a file that does not exist yet: SQLITE_CANTOPEN); writes,
//              syncs, truncations and deletes fail (SQLITE_IOERR_<call>); an access check for
//              writing answers "not writable".
// Reads are never served from a memory map here (xFetch declines), so that every page read is
// an xRead that can fail: a failed read of a mapped page would be a SIGBUS, not an error code,
// which no VFS can hand back (the library maps its reads: docs/faults.md).
//
// Calls are counted from Arm (per fault: the calls it could hit); with `fail_at` 0 nothing
// fails and Calls() says how many there were, which bounds the fault points to try.
//
// Threading: calls from any thread are counted under one mutex, in the order they happen (the
// memory uses its connection from one thread at a time, so the order is the same each run).
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <cstring>
#include <mutex>
#include <string>

namespace oe3d::memory::testing {

enum class Fault { kIoError, kDiskFull, kReadOnly };

inline const char* FaultName(Fault fault) {
    switch (fault) {
        case Fault::kIoError:
            return "io-error";
        case Fault::kDiskFull:
            return "disk-full";
        case Fault::kReadOnly:
            return "read-only";
    }
    return "?";
}

class FaultVfs {
  public:
    static constexpr const char* kName = "oe3d-faults";

    // Registers the VFS (once; not as the default) and returns it.
    static FaultVfs& Get() {
        static FaultVfs vfs;
        return vfs;
    }

    // From now on counts the calls `fault` can hit; the `fail_at`-th (1-based; 0 = none) fails,
    // and with `persistent` every later one too.
    void Arm(Fault fault, std::int64_t fail_at, bool persistent) {
        std::lock_guard lock(mutex_);
        fault_ = fault;
        fail_at_ = fail_at;
        persistent_ = persistent;
        calls_ = 0;
        failed_ = 0;
        first_failed_.clear();
    }
    // Stops failing (the count goes on).
    void Disarm() {
        std::lock_guard lock(mutex_);
        fail_at_ = 0;
    }
    std::int64_t Calls() {
        std::lock_guard lock(mutex_);
        return calls_;
    }
    // How many calls were made to fail since Arm.
    std::int64_t Failed() {
        std::lock_guard lock(mutex_);
        return failed_;
    }
    // What the first call made to fail was ("write", "unlock", ...; empty if none).
    std::string FirstFailedCall() {
        std::lock_guard lock(mutex_);
        return first_failed_;
    }

  private:
    enum class Call {
        kOpen,
        kRead,
        kWrite,
        kSync,
        kTruncate,
        kFileSize,
        kLock,
        kUnlock,
        kReservedLock,
        kDelete,
        kAccess
    };

    struct File {
        sqlite3_file base;  // base.pMethods = &kMethods
        sqlite3_file* real;
    };

    FaultVfs() {
        real_ = sqlite3_vfs_find(nullptr);
        vfs_ = *real_;
        vfs_.szOsFile = static_cast<int>(RealOffset() + static_cast<std::size_t>(real_->szOsFile));
        vfs_.pNext = nullptr;
        vfs_.zName = kName;
        vfs_.pAppData = this;
        vfs_.xOpen = &Open;
        vfs_.xDelete = &Delete;
        vfs_.xAccess = &Access;
        sqlite3_vfs_register(&vfs_, 0);
    }

    static const char* CallName(Call call) {
        static constexpr const char* kNames[] = {"open",          "read",      "write", "sync",
                                                 "truncate",      "file size", "lock",  "unlock",
                                                 "reserved lock", "delete",    "access"};
        return kNames[static_cast<int>(call)];
    }

    static std::size_t RealOffset() { return (sizeof(File) + 15) / 16 * 16; }
    static FaultVfs& Of(sqlite3_vfs* vfs) { return *static_cast<FaultVfs*>(vfs->pAppData); }
    static File& Of(sqlite3_file* file) { return *reinterpret_cast<File*>(file); }
    static sqlite3_file* Real(sqlite3_file* file) { return Of(file).real; }

    static bool Hits(Fault fault, Call call) {
        switch (fault) {
            case Fault::kIoError:
                return true;
            case Fault::kDiskFull:
                return call == Call::kWrite;
            case Fault::kReadOnly:
                return call == Call::kOpen || call == Call::kWrite || call == Call::kSync ||
                       call == Call::kTruncate || call == Call::kDelete || call == Call::kAccess;
        }
        return false;
    }

    // Counts a call `fault` can hit; true when it must fail.
    bool Fails(Call call) {
        std::lock_guard lock(mutex_);
        if (!Hits(fault_, call)) return false;
        ++calls_;
        const bool fails =
            fail_at_ > 0 && (calls_ == fail_at_ || (persistent_ && calls_ > fail_at_));
        if (fails && failed_++ == 0) first_failed_ = CallName(call);
        return fails;
    }
    Fault fault() {
        std::lock_guard lock(mutex_);
        return fault_;
    }

    static int IoErrorOf(Call call) {
        switch (call) {
            case Call::kOpen:
                return SQLITE_CANTOPEN;
            case Call::kRead:
                return SQLITE_IOERR_READ;
            case Call::kWrite:
                return SQLITE_IOERR_WRITE;
            case Call::kSync:
                return SQLITE_IOERR_FSYNC;
            case Call::kTruncate:
                return SQLITE_IOERR_TRUNCATE;
            case Call::kFileSize:
                return SQLITE_IOERR_FSTAT;
            case Call::kLock:
                return SQLITE_IOERR_LOCK;
            case Call::kUnlock:
                return SQLITE_IOERR_UNLOCK;
            case Call::kReservedLock:
                return SQLITE_IOERR_CHECKRESERVEDLOCK;
            case Call::kDelete:
                return SQLITE_IOERR_DELETE;
            case Call::kAccess:
                return SQLITE_IOERR_ACCESS;
        }
        return SQLITE_IOERR;
    }

    // The error a failing call returns (kOpen and kAccess under kReadOnly are handled apart).
    static int ErrorOf(Fault fault, Call call) {
        return fault == Fault::kDiskFull ? SQLITE_FULL : IoErrorOf(call);
    }

    // ---- the VFS ----

    static int Open(sqlite3_vfs* vfs, const char* name, sqlite3_file* file, int flags,
                    int* out_flags) {
        FaultVfs& self = Of(vfs);
        File& wrapper = Of(file);
        wrapper.base.pMethods = nullptr;
        wrapper.real =
            reinterpret_cast<sqlite3_file*>(reinterpret_cast<char*>(file) + RealOffset());
        std::memset(wrapper.real, 0, static_cast<std::size_t>(self.real_->szOsFile));
        const bool writes = (flags & SQLITE_OPEN_READWRITE) != 0;
        if (self.Fails(Call::kOpen)) {
            if (self.fault() != Fault::kReadOnly) return SQLITE_CANTOPEN;
            if (writes) {
                // As the unix VFS on EROFS: an existing file is opened read-only instead; a new
                // one cannot be made.
                int exists = 0;
                if (name == nullptr ||
                    self.real_->xAccess(self.real_, name, SQLITE_ACCESS_EXISTS, &exists) !=
                        SQLITE_OK ||
                    !exists) {
                    return SQLITE_CANTOPEN;
                }
                flags = (flags & ~(SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE |
                                   SQLITE_OPEN_EXCLUSIVE | SQLITE_OPEN_DELETEONCLOSE)) |
                        SQLITE_OPEN_READONLY;
            }
        }
        const int rc = self.real_->xOpen(self.real_, name, wrapper.real, flags, out_flags);
        if (rc != SQLITE_OK) {
            if (wrapper.real->pMethods != nullptr) wrapper.real->pMethods->xClose(wrapper.real);
            return rc;
        }
        wrapper.base.pMethods = &kMethods;
        return SQLITE_OK;
    }

    static int Delete(sqlite3_vfs* vfs, const char* name, int sync_dir) {
        FaultVfs& self = Of(vfs);
        if (self.Fails(Call::kDelete)) return SQLITE_IOERR_DELETE;
        return self.real_->xDelete(self.real_, name, sync_dir);
    }

    static int Access(sqlite3_vfs* vfs, const char* name, int flags, int* result) {
        FaultVfs& self = Of(vfs);
        if (self.Fails(Call::kAccess)) {
            if (self.fault() != Fault::kReadOnly) return SQLITE_IOERR_ACCESS;
            if (flags == SQLITE_ACCESS_READWRITE) {
                *result = 0;
                return SQLITE_OK;
            }
        }
        return self.real_->xAccess(self.real_, name, flags, result);
    }

    // ---- the files ----

    static FaultVfs& Self() { return Get(); }

    static int Close(sqlite3_file* file) {
        sqlite3_file* real = Real(file);
        const int rc = real->pMethods->xClose(real);
        Of(file).base.pMethods = nullptr;
        return rc;
    }
    static int Read(sqlite3_file* file, void* buffer, int amount, sqlite3_int64 offset) {
        if (Self().Fails(Call::kRead)) return ErrorOf(Self().fault(), Call::kRead);
        return Real(file)->pMethods->xRead(Real(file), buffer, amount, offset);
    }
    static int Write(sqlite3_file* file, const void* buffer, int amount, sqlite3_int64 offset) {
        if (Self().Fails(Call::kWrite)) return ErrorOf(Self().fault(), Call::kWrite);
        return Real(file)->pMethods->xWrite(Real(file), buffer, amount, offset);
    }
    static int Truncate(sqlite3_file* file, sqlite3_int64 size) {
        if (Self().Fails(Call::kTruncate)) return ErrorOf(Self().fault(), Call::kTruncate);
        return Real(file)->pMethods->xTruncate(Real(file), size);
    }
    static int Sync(sqlite3_file* file, int flags) {
        if (Self().Fails(Call::kSync)) return ErrorOf(Self().fault(), Call::kSync);
        return Real(file)->pMethods->xSync(Real(file), flags);
    }
    static int FileSize(sqlite3_file* file, sqlite3_int64* size) {
        if (Self().Fails(Call::kFileSize)) return ErrorOf(Self().fault(), Call::kFileSize);
        return Real(file)->pMethods->xFileSize(Real(file), size);
    }
    static int Lock(sqlite3_file* file, int level) {
        if (Self().Fails(Call::kLock)) return ErrorOf(Self().fault(), Call::kLock);
        return Real(file)->pMethods->xLock(Real(file), level);
    }
    static int Unlock(sqlite3_file* file, int level) {
        if (Self().Fails(Call::kUnlock)) return ErrorOf(Self().fault(), Call::kUnlock);
        return Real(file)->pMethods->xUnlock(Real(file), level);
    }
    static int CheckReservedLock(sqlite3_file* file, int* out) {
        if (Self().Fails(Call::kReservedLock)) return ErrorOf(Self().fault(), Call::kReservedLock);
        return Real(file)->pMethods->xCheckReservedLock(Real(file), out);
    }
    static int FileControl(sqlite3_file* file, int op, void* arg) {
        return Real(file)->pMethods->xFileControl(Real(file), op, arg);
    }
    static int SectorSize(sqlite3_file* file) {
        return Real(file)->pMethods->xSectorSize(Real(file));
    }
    static int DeviceCharacteristics(sqlite3_file* file) {
        return Real(file)->pMethods->xDeviceCharacteristics(Real(file));
    }
    static int ShmMap(sqlite3_file* file, int region, int size, int extend, void volatile** p) {
        return Real(file)->pMethods->xShmMap(Real(file), region, size, extend, p);
    }
    static int ShmLock(sqlite3_file* file, int offset, int n, int flags) {
        return Real(file)->pMethods->xShmLock(Real(file), offset, n, flags);
    }
    static void ShmBarrier(sqlite3_file* file) { Real(file)->pMethods->xShmBarrier(Real(file)); }
    static int ShmUnmap(sqlite3_file* file, int delete_flag) {
        return Real(file)->pMethods->xShmUnmap(Real(file), delete_flag);
    }
    // No memory map: every page is read with xRead (above).
    static int Fetch(sqlite3_file*, sqlite3_int64, int, void** p) {
        *p = nullptr;
        return SQLITE_OK;
    }
    static int Unfetch(sqlite3_file*, sqlite3_int64, void*) { return SQLITE_OK; }

    static constexpr sqlite3_io_methods kMethods = {3,
                                                    &Close,
                                                    &Read,
                                                    &Write,
                                                    &Truncate,
                                                    &Sync,
                                                    &FileSize,
                                                    &Lock,
                                                    &Unlock,
                                                    &CheckReservedLock,
                                                    &FileControl,
                                                    &SectorSize,
                                                    &DeviceCharacteristics,
                                                    &ShmMap,
                                                    &ShmLock,
                                                    &ShmBarrier,
                                                    &ShmUnmap,
                                                    &Fetch,
                                                    &Unfetch};

    sqlite3_vfs* real_ = nullptr;
    sqlite3_vfs vfs_{};
    std::mutex mutex_;
    Fault fault_ = Fault::kIoError;
    std::int64_t fail_at_ = 0;
    bool persistent_ = false;
    std::int64_t calls_ = 0;
    std::int64_t failed_ = 0;
    std::string first_failed_;
};

}  // namespace oe3d::memory::testing
