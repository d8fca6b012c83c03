#include "oe3d/core/bytes.h"

#include <sys/mman.h>

#include <cstdlib>
#include <new>

namespace oe3d {

void AdviseHugePages(void* p, std::size_t bytes) noexcept {
    constexpr std::uintptr_t kHugePage = kHugePageBytes;
    if (p == nullptr || bytes < kHugePagesFrom) return;
    const auto start = reinterpret_cast<std::uintptr_t>(p);
    const std::uintptr_t first = (start + kHugePage - 1) & ~(kHugePage - 1);
    const std::uintptr_t end = (start + bytes) & ~(kHugePage - 1);
    if (end > first) ::madvise(reinterpret_cast<void*>(first), end - first, MADV_HUGEPAGE);
}

void* AllocateLarge(std::size_t bytes) {
    if (bytes < kHugePagesFrom) return ::operator new(bytes);  // the ordinary allocator
    const std::size_t rounded = (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    void* p = std::aligned_alloc(kHugePageBytes, rounded);
    if (p == nullptr) throw std::bad_alloc();
    AdviseHugePages(p, rounded);
    return p;
}

void FreeLarge(void* p, std::size_t bytes) noexcept {
    if (bytes < kHugePagesFrom) {
        ::operator delete(p);
    } else {
        std::free(p);
    }
}

void ByteWriter::Reserve(std::size_t bytes) {
    const bool grows = bytes > bytes_.capacity();
    bytes_.reserve(bytes);
    if (grows) AdviseHugePages(bytes_.data(), bytes_.capacity());
}

void ByteWriter::PutShared(std::span<const std::uint8_t> bytes,
                           const std::shared_ptr<const void>& owner) {
    if (!owner || bytes.size() < kSharedFrom) {
        PutBytes(bytes);
        return;
    }
    shared_.push_back({bytes_.size(), bytes, owner});
    shared_bytes_ += bytes.size();
}

void ByteWriter::Append(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
}

std::vector<std::span<const std::uint8_t>> ByteWriter::Pieces() const {
    std::vector<std::span<const std::uint8_t>> pieces;
    pieces.reserve(2 * shared_.size() + 1);
    std::size_t from = 0;
    for (const Shared& shared : shared_) {
        if (shared.at > from) pieces.emplace_back(bytes_.data() + from, shared.at - from);
        pieces.push_back(shared.bytes);
        from = shared.at;
    }
    if (bytes_.size() > from) pieces.emplace_back(bytes_.data() + from, bytes_.size() - from);
    return pieces;
}

void ByteWriter::Flatten() const {
    if (shared_.empty()) return;
    std::vector<std::uint8_t> flat;
    flat.reserve(size());
    AdviseHugePages(flat.data(), flat.capacity());
    for (const auto piece : Pieces()) flat.insert(flat.end(), piece.begin(), piece.end());
    bytes_ = std::move(flat);
    shared_.clear();
    shared_bytes_ = 0;
}

const std::vector<std::uint8_t>& ByteWriter::bytes() const {
    Flatten();
    return bytes_;
}

std::vector<std::uint8_t> ByteWriter::Release() {
    Flatten();
    return std::move(bytes_);
}

void ByteWriter::Header(std::string_view tag, std::uint32_t version) {
    if (tag.size() != 4) throw InvalidInput("ByteWriter: tag must have four characters");
    bytes_.insert(bytes_.end(), tag.begin(), tag.end());
    Put(version);
}

void ByteWriter::PutString(std::string_view text) {
    Put<std::uint64_t>(text.size());
    bytes_.insert(bytes_.end(), text.begin(), text.end());
}

void ByteWriter::PutMatrix(FeatureMatrixRef matrix) {
    Put<std::uint64_t>(static_cast<std::uint64_t>(matrix.rows()));
    Put<std::uint64_t>(static_cast<std::uint64_t>(matrix.cols()));
    if (matrix.outerStride() == matrix.cols()) {
        const auto* p = reinterpret_cast<const std::uint8_t*>(matrix.data());
        bytes_.insert(bytes_.end(), p, p + matrix.size() * sizeof(float));
        return;
    }
    for (Eigen::Index r = 0; r < matrix.rows(); ++r) {
        const auto* p = reinterpret_cast<const std::uint8_t*>(matrix.row(r).data());
        bytes_.insert(bytes_.end(), p, p + matrix.cols() * sizeof(float));
    }
}

void ByteWriter::PutVector(const Vector& vector) {
    PutArray(std::span<const float>(vector.data(), static_cast<std::size_t>(vector.size())));
}

void ByteWriter::PutBlob(std::span<const std::uint8_t> blob) { PutArray(blob); }

ByteReader::ByteReader(std::span<const std::uint8_t> bytes, std::string what)
    : bytes_(bytes), what_(std::move(what)) {}

std::uint32_t ByteReader::ExpectHeader(std::string_view tag, std::uint32_t max_version) {
    Need(4);
    const std::string_view found(reinterpret_cast<const char*>(bytes_.data() + offset_), 4);
    if (found != tag) Fail("expected a '" + std::string(tag) + "' block");
    offset_ += 4;
    const auto version = Get<std::uint32_t>();
    if (version == 0 || version > max_version) {
        Fail("'" + std::string(tag) + "' version " + std::to_string(version) +
             " is newer than this build reads (" + std::to_string(max_version) + ")");
    }
    return version;
}

std::string ByteReader::GetString() {
    const auto n = Get<std::uint64_t>();
    if (n > bytes_.size() - offset_) Fail("string length past the end");
    std::string text(reinterpret_cast<const char*>(bytes_.data() + offset_),
                     static_cast<std::size_t>(n));
    offset_ += static_cast<std::size_t>(n);
    return text;
}

const std::uint8_t* ByteReader::TakeMatrix(Eigen::Index& rows, Eigen::Index& cols) {
    const auto r = Get<std::uint64_t>();
    const auto c = Get<std::uint64_t>();
    // No dimension exceeds the artefact's size either: an empty matrix must not claim 2^63
    // columns (a negative Eigen index) or 2^31 (a long loop over none).
    const std::size_t left = (bytes_.size() - offset_) / sizeof(float);
    if (r > bytes_.size() || c > bytes_.size() || (c != 0 && r > left / c)) {
        Fail("matrix size past the end");
    }
    rows = static_cast<Eigen::Index>(r);
    cols = static_cast<Eigen::Index>(c);
    const std::uint8_t* floats = bytes_.data() + offset_;
    offset_ += static_cast<std::size_t>(r * c) * sizeof(float);
    return floats;
}

FeatureMatrix ByteReader::GetMatrix() {
    Eigen::Index rows = 0;
    Eigen::Index cols = 0;
    const std::uint8_t* floats = TakeMatrix(rows, cols);
    FeatureMatrix matrix(rows, cols);
    if (matrix.size() > 0) std::memcpy(matrix.data(), floats, matrix.size() * sizeof(float));
    return matrix;
}

Vector ByteReader::GetVector() {
    const auto n = Get<std::uint64_t>();
    if (n > (bytes_.size() - offset_) / sizeof(float)) Fail("array length past the end");
    Vector vector(static_cast<Eigen::Index>(n));
    if (n > 0) std::memcpy(vector.data(), bytes_.data() + offset_, n * sizeof(float));
    offset_ += static_cast<std::size_t>(n) * sizeof(float);
    return vector;
}

std::vector<std::uint8_t> ByteReader::GetBlob() { return GetArray<std::uint8_t>(); }

void ByteReader::ExpectEnd() const {
    if (!AtEnd()) Fail(std::to_string(bytes_.size() - offset_) + " unexpected trailing bytes");
}

void ByteReader::Fail(const std::string& problem) const {
    throw FormatError(what_ + ": " + problem);
}

void ByteReader::Need(std::size_t n) const {
    if (n > bytes_.size() - offset_) Fail("truncated");
}

}  // namespace oe3d
