// Versioned little-endian binary encoding for saved artefacts (method states, cached features).
//
// Every artefact starts with a four-character tag and a major version (ByteWriter::Header,
// ByteReader::ExpectHeader); an unknown tag or a newer major version is a FormatError, never a
// crash. Readers check every length against what is left, so a truncated or corrupted blob is
// a FormatError too.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/types.h"

namespace oe3d {

class ByteWriter {
  public:
    void Header(std::string_view tag, std::uint32_t version);

    template <typename T>
    requires std::is_arithmetic_v<T>
    void Put(T value) {
        const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
        bytes_.insert(bytes_.end(), p, p + sizeof(T));
    }
    template <typename T>
    requires std::is_arithmetic_v<T>
    void PutArray(std::span<const T> values) {
        Put<std::uint64_t>(values.size());
        const auto* p = reinterpret_cast<const std::uint8_t*>(values.data());
        bytes_.insert(bytes_.end(), p, p + values.size_bytes());
    }
    void PutString(std::string_view text);
    void PutMatrix(const FeatureMatrix& matrix);
    void PutVector(const Vector& vector);
    void PutBlob(std::span<const std::uint8_t> blob);

    const std::vector<std::uint8_t>& bytes() const { return bytes_; }
    std::vector<std::uint8_t> Release() { return std::move(bytes_); }

  private:
    std::vector<std::uint8_t> bytes_;
};

class ByteReader {
  public:
    // `what` names the artefact in error messages (e.g. "memory kitchen.oe3d: method state").
    ByteReader(std::span<const std::uint8_t> bytes, std::string what);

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
    Vector GetVector();
    std::vector<std::uint8_t> GetBlob();

    bool AtEnd() const { return offset_ == bytes_.size(); }
    // Throws unless every byte was read (catches trailing garbage).
    void ExpectEnd() const;
    [[noreturn]] void Fail(const std::string& problem) const;

  private:
    void Need(std::size_t n) const;

    std::span<const std::uint8_t> bytes_;
    std::size_t offset_ = 0;
    std::string what_;
};

}  // namespace oe3d
