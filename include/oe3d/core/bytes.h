// Versioned little-endian binary encoding for saved artefacts (method states, cached features).
//
// Every artefact starts with a four-character tag and a major version (ByteWriter::Header,
// ByteReader::ExpectHeader); an unknown tag or a newer major version is a FormatError, never a
// crash. Readers check every length against what is left, so a truncated or corrupted blob is
// a FormatError too.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/types.h"

namespace oe3d {

// Bytes kept from a ByteReader for later (a part decoded only when something needs it, or
// written back as it was): a view of the reader's bytes while their owner lives when the reader
// has one, else a copy. Appending makes it a copy.
class SharedBytes {
  public:
    SharedBytes() = default;
    SharedBytes(std::span<const std::uint8_t> bytes, std::shared_ptr<const void> owner)
        : owner_(std::move(owner)), view_(bytes) {
        if (!owner_) {
            copy_.assign(bytes.begin(), bytes.end());
            view_ = copy_;
        }
    }
    SharedBytes(const SharedBytes& other) { *this = other; }
    SharedBytes& operator=(const SharedBytes& other) {
        if (this == &other) return *this;
        owner_ = other.owner_;
        copy_ = other.copy_;
        view_ = owner_ ? other.view_ : std::span<const std::uint8_t>(copy_);
        return *this;
    }
    SharedBytes(SharedBytes&& other) noexcept { *this = std::move(other); }
    SharedBytes& operator=(SharedBytes&& other) noexcept {
        owner_ = std::move(other.owner_);
        const bool copied = !owner_;
        copy_ = std::move(other.copy_);
        view_ = copied ? std::span<const std::uint8_t>(copy_) : other.view_;
        other.view_ = {};
        return *this;
    }

    std::span<const std::uint8_t> span() const { return view_; }
    // What keeps the viewed bytes alive; null when the bytes are a copy of their own.
    const std::shared_ptr<const void>& owner() const { return owner_; }
    void Append(std::span<const std::uint8_t> bytes) {
        if (owner_) {
            copy_.assign(view_.begin(), view_.end());
            owner_.reset();
        }
        copy_.insert(copy_.end(), bytes.begin(), bytes.end());
        view_ = copy_;
    }

  private:
    std::shared_ptr<const void> owner_;
    std::vector<std::uint8_t> copy_;
    std::span<const std::uint8_t> view_;
};

// A transparent huge page, and the smallest buffer worth advising as huge pages.
inline constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
inline constexpr std::size_t kHugePagesFrom = 2 * kHugePageBytes;

// Advises the kernel to back the whole 2 MiB pages within [p, p + bytes) with transparent huge
// pages when `bytes` is at least kHugePagesFrom (a memory's contents: one page fault per 2 MiB
// instead of per 4 KiB). Advice only: nothing changes where THP is off, and no content depends
// on it.
void AdviseHugePages(void* p, std::size_t bytes) noexcept;

// Memory for `bytes` bytes that need not be zeroed; from kHugePagesFrom on aligned to 2 MiB and
// advised as huge pages, so that filling megabytes takes one page fault per 2 MiB instead of
// per 4 KiB (a memory's contents, the stored representations restored from them). Release with
// FreeLarge(p, bytes).
void* AllocateLarge(std::size_t bytes);
void FreeLarge(void* p, std::size_t bytes) noexcept;

// Writes a content. Besides its own bytes it can hold bytes that another owner keeps alive
// (PutShared), without copying them: a save puts the parts of a content that did not change
// this way (the parts a restored agent views where they lie in its loaded content), and a
// memory then neither copies them nor re-hashes or rewrites their chunks (Pieces).
class ByteWriter {
  public:
    ByteWriter() = default;
    ByteWriter(ByteWriter&&) noexcept = default;
    ByteWriter& operator=(ByteWriter&&) noexcept = default;
    ByteWriter(const ByteWriter&) = delete;
    ByteWriter& operator=(const ByteWriter&) = delete;

    void Header(std::string_view tag, std::uint32_t version);

    template <typename T>
    requires std::is_arithmetic_v<T>
    void Put(T value) { Append(&value, sizeof(T)); }
    template <typename T>
    requires std::is_arithmetic_v<T>
    void PutArray(std::span<const T> values) {
        Put<std::uint64_t>(values.size());
        Append(values.data(), values.size_bytes());
    }
    void PutString(std::string_view text);
    void PutMatrix(FeatureMatrixRef matrix);
    void PutVector(const Vector& vector);
    void PutBlob(std::span<const std::uint8_t> blob);
    // Appends bytes as they are (no length): a part copied verbatim from what a ByteReader took
    // (ByteReader::Take), so that re-saving an unchanged part costs a copy, not its decoding.
    void PutBytes(std::span<const std::uint8_t> bytes) { Append(bytes.data(), bytes.size()); }
    // Appends `bytes` as they are (no length), held where they lie when `owner` keeps them
    // alive and they are at least kSharedFrom bytes, else copied. The same content as PutBytes.
    void PutShared(std::span<const std::uint8_t> bytes, const std::shared_ptr<const void>& owner);
    void PutShared(const SharedBytes& bytes) { PutShared(bytes.span(), bytes.owner()); }
    // Zero bytes until size() is a multiple of `alignment` (ByteReader::SkipPadding reads them):
    // what follows then lies aligned in a content whose start is.
    void PadTo(std::size_t alignment) {
        while (size() % alignment != 0) bytes_.push_back(0);
    }
    // Room for `bytes` bytes of the writer's own; from 4 MiB on, advised as transparent huge
    // pages (AdviseHugePages): a saved state of megabytes is written into it in far fewer page
    // faults.
    void Reserve(std::size_t bytes);
    // The content's length, and how much of it are the writer's own bytes.
    std::size_t size() const { return bytes_.size() + shared_bytes_; }
    std::size_t OwnSize() const { return bytes_.size(); }

    // The content in order: the writer's own bytes between the shared parts (valid while the
    // writer lives and is not written to).
    std::vector<std::span<const std::uint8_t>> Pieces() const;
    // The content in one piece (the shared parts are copied in, once).
    const std::vector<std::uint8_t>& bytes() const;
    std::vector<std::uint8_t> Release();

    // PutShared copies anything shorter (a piece costs more than copying a few bytes).
    static constexpr std::size_t kSharedFrom = 512;

  private:
    struct Shared {
        std::size_t at;  // its place: before bytes_[at]
        std::span<const std::uint8_t> bytes;
        std::shared_ptr<const void> owner;
    };
    void Flatten() const;
    void Append(const void* data, std::size_t size);

    mutable std::vector<std::uint8_t> bytes_;
    mutable std::vector<Shared> shared_;
    mutable std::size_t shared_bytes_ = 0;
};

class ByteReader {
  public:
    // `what` names the artefact in error messages (e.g. "memory kitchen.oe3d: method state").
    ByteReader(std::span<const std::uint8_t> bytes, std::string what);
    // `owner` keeps `bytes` alive: what TakeShared returns then views them instead of copying.
    ByteReader(std::span<const std::uint8_t> bytes, std::string what,
               std::shared_ptr<const void> owner)
        : ByteReader(bytes, std::move(what)) {
        owner_ = std::move(owner);
    }

    // Reads the tag and version; returns the version. Throws FormatError on another tag or a
    // version above `max_version`.
    std::uint32_t ExpectHeader(std::string_view tag, std::uint32_t max_version);

    template <typename T>
    requires std::is_arithmetic_v<T> T Get() {
        Need(sizeof(T));
        T value;
        std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
        offset_ += sizeof(T);
        return value;
    }
    template <typename T>
    requires std::is_arithmetic_v<T> std::vector<T> GetArray() {
        const auto n = Get<std::uint64_t>();
        if (n > (bytes_.size() - offset_) / sizeof(T)) Fail("array length past the end");
        std::vector<T> values(static_cast<std::size_t>(n));
        if (n > 0) std::memcpy(values.data(), bytes_.data() + offset_, values.size() * sizeof(T));
        offset_ += values.size() * sizeof(T);
        return values;
    }
    std::string GetString();
    FeatureMatrix GetMatrix();
    // What PutMatrix wrote, as it lies: sets rows and cols, returns the first float's byte
    // (checked as GetMatrix checks; valid while the bytes are).
    const std::uint8_t* TakeMatrix(Eigen::Index& rows, Eigen::Index& cols);
    Vector GetVector();
    std::vector<std::uint8_t> GetBlob();
    // The next n bytes as they are (FormatError past the end); valid while the bytes are.
    std::span<const std::uint8_t> Take(std::size_t n) {
        Need(n);
        const auto taken = bytes_.subspan(offset_, n);
        offset_ += n;
        return taken;
    }
    // Skips what ByteWriter::PadTo(alignment) wrote here; FormatError unless they are zeros.
    void SkipPadding(std::size_t alignment) {
        while (offset_ % alignment != 0) {
            if (Get<std::uint8_t>() != 0) Fail("padding is not zero");
        }
    }
    // Skips what PutArray<T> wrote (checked like GetArray); returns the element count.
    template <typename T>
    requires std::is_arithmetic_v<T> std::uint64_t SkipArray() {
        const auto n = Get<std::uint64_t>();
        if (n > (bytes_.size() - offset_) / sizeof(T)) Fail("array length past the end");
        offset_ += static_cast<std::size_t>(n) * sizeof(T);
        return n;
    }
    // Bytes [start, offset()) of what was read, kept (SharedBytes).
    SharedBytes KeepSince(std::size_t start) const {
        return SharedBytes(bytes_.subspan(start, offset_ - start), owner_);
    }
    // What keeps the bytes alive (null when the reader was given none).
    const std::shared_ptr<const void>& owner() const { return owner_; }
    const std::string& what() const { return what_; }
    std::size_t offset() const { return offset_; }
    std::size_t size() const { return bytes_.size(); }
    std::span<const std::uint8_t> bytes() const { return bytes_; }

    bool AtEnd() const { return offset_ == bytes_.size(); }
    // Throws unless every byte was read (catches trailing garbage).
    void ExpectEnd() const;
    [[noreturn]] void Fail(const std::string& problem) const;

  private:
    void Need(std::size_t n) const;

    std::span<const std::uint8_t> bytes_;
    std::size_t offset_ = 0;
    std::string what_;
    std::shared_ptr<const void> owner_;
};

}  // namespace oe3d
