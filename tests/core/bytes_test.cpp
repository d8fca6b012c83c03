#include "oe3d/core/bytes.h"

#include <gtest/gtest.h>

namespace oe3d {
namespace {

TEST(Bytes, RoundTrip) {
    ByteWriter out;
    out.Header("TEST", 2);
    out.Put<int>(-5);
    out.Put<double>(0.25);
    out.PutString("bowl");
    FeatureMatrix m(2, 3);
    m << 1, 2, 3, 4, 5, 6;
    out.PutMatrix(m);
    const std::vector<int> values{1, 2, 3};
    out.PutArray(std::span<const int>(values));

    const auto bytes = out.Release();
    ByteReader in(bytes, "test blob");
    EXPECT_EQ(in.ExpectHeader("TEST", 3), 2u);
    EXPECT_EQ(in.Get<int>(), -5);
    EXPECT_EQ(in.Get<double>(), 0.25);
    EXPECT_EQ(in.GetString(), "bowl");
    EXPECT_EQ(in.GetMatrix(), m);
    EXPECT_EQ(in.GetArray<int>(), values);
    in.ExpectEnd();
}

TEST(Bytes, NewerVersionIsFormatError) {
    ByteWriter out;
    out.Header("TEST", 9);
    const auto bytes = out.Release();
    ByteReader in(bytes, "blob");
    EXPECT_THROW(in.ExpectHeader("TEST", 2), FormatError);
}

TEST(Bytes, WrongTagIsFormatError) {
    ByteWriter out;
    out.Header("ABCD", 1);
    const auto bytes = out.Release();
    ByteReader in(bytes, "blob");
    EXPECT_THROW(in.ExpectHeader("TEST", 1), FormatError);
}

TEST(Bytes, EveryTruncationIsFormatErrorNeverACrash) {
    ByteWriter out;
    out.Header("TEST", 1);
    out.PutString("a string");
    out.PutMatrix(FeatureMatrix::Ones(4, 4));
    const auto bytes = out.Release();
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        std::span<const std::uint8_t> part(bytes.data(), n);
        ByteReader in(part, "blob");
        EXPECT_THROW(
            {
                in.ExpectHeader("TEST", 1);
                in.GetString();
                in.GetMatrix();
            },
            FormatError)
            << n;
    }
}

TEST(Bytes, HugeLengthIsFormatError) {
    ByteWriter out;
    out.Put<std::uint64_t>(~0ULL);
    out.Put<std::uint64_t>(~0ULL);
    const auto bytes = out.Release();
    ByteReader in(bytes, "blob");
    EXPECT_THROW(in.GetMatrix(), FormatError);
}

}  // namespace
}  // namespace oe3d
