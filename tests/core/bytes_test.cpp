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

// Bytes put shared are held where they lie (a piece of their own) when an owner keeps them alive
// and they are long enough, else copied; either way the content is what PutBytes would write,
// in one piece (bytes, Release) or in pieces, and padding counts the held bytes.
TEST(Bytes, SharedBytesAreHeldWhereTheyLieAndReadAsCopied) {
    auto kept = std::make_shared<std::vector<std::uint8_t>>(5000);
    for (std::size_t i = 0; i < kept->size(); ++i) kept->at(i) = static_cast<std::uint8_t>(i * 7);
    const std::span<const std::uint8_t> all(*kept);
    ByteWriter shared;
    ByteWriter copied;
    for (ByteWriter* out : {&shared, &copied}) {
        out->Header("TEST", 1);
        if (out == &shared) {
            out->PutShared(all.subspan(3, 1001), kept);
            out->PutShared(all.subspan(2000, 1000), kept);  // adjacent pieces, nothing between
            out->PutShared(all.subspan(10, 100), kept);     // short: copied
            out->PutShared(SharedBytes(all.subspan(4000, 999), nullptr));  // no owner: copied
        } else {
            out->PutBytes(all.subspan(3, 1001));
            out->PutBytes(all.subspan(2000, 1000));
            out->PutBytes(all.subspan(10, 100));
            out->PutBytes(all.subspan(4000, 999));
        }
        out->PadTo(8);
        out->Put<std::uint32_t>(77);
    }
    EXPECT_EQ(shared.size(), copied.size());
    EXPECT_EQ(shared.size() % 4, 0u);
    EXPECT_EQ(shared.OwnSize(), copied.size() - 2001);
    const auto pieces = shared.Pieces();
    ASSERT_EQ(pieces.size(), 4u);  // header, two held pieces, the rest
    EXPECT_EQ(pieces[1].data(), kept->data() + 3);
    EXPECT_EQ(pieces[2].data(), kept->data() + 2000);
    std::vector<std::uint8_t> joined;
    for (const auto piece : pieces) joined.insert(joined.end(), piece.begin(), piece.end());
    EXPECT_EQ(joined, copied.bytes());
    EXPECT_EQ(shared.bytes(), copied.bytes());
    EXPECT_EQ(shared.Pieces().size(), 1u);  // put together once
    EXPECT_EQ(shared.Release(), copied.Release());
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
