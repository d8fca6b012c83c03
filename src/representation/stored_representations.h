// Private to oe3d::representation: each stored instance's representation, as a method over
// shared words compares it, kept until what it was computed from changes.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <stdexcept>
#include <vector>

#include "oe3d/core/types.h"

namespace oe3d::representation::detail {

// One category's stored representations of one kind: rows() vectors of cols() floats, one after
// another in one block of memory (stride() floats from one row's start to the next), so that a
// recognition reads them as one stream and a restored memory decodes them without an allocation
// each (20,000 of them at 10,000 hybrid instances). A block either owns its floats (recomputed:
// Reset, SetRow) or views floats that another owner keeps alive (restored: View, the rows where
// they lie in the loaded caches, each after its length).
class RowBlock {
  public:
    RowBlock() = default;
    RowBlock(const RowBlock& other) { *this = other; }
    RowBlock& operator=(const RowBlock& other) {
        if (this == &other) return *this;
        owned_ = other.owned_;
        owner_ = other.owner_;
        rows_ = other.rows_;
        cols_ = other.cols_;
        stride_ = other.stride_;
        data_ = owner_ ? other.data_ : owned_.data();
        return *this;
    }
    RowBlock(RowBlock&& other) noexcept { *this = std::move(other); }
    RowBlock& operator=(RowBlock&& other) noexcept {
        owner_ = std::move(other.owner_);
        const bool owned = !owner_;
        const float* viewed = other.data_;
        owned_ = std::move(other.owned_);
        rows_ = other.rows_;
        cols_ = other.cols_;
        stride_ = other.stride_;
        data_ = owned ? owned_.data() : viewed;
        other.rows_ = 0;
        other.data_ = nullptr;
        return *this;
    }

    std::size_t rows() const { return rows_; }
    std::size_t cols() const { return cols_; }
    std::size_t stride() const { return stride_; }
    // What keeps viewed rows alive (View); null for an owned block.
    const std::shared_ptr<const void>& owner() const { return owner_; }
    std::span<const float> Row(std::size_t i) const { return {data_ + i * stride_, cols_}; }

    // `rows` zero rows of `cols` floats, owned.
    void Reset(std::size_t rows, std::size_t cols) {
        owner_.reset();
        owned_.assign(rows * cols, 0.0f);
        rows_ = rows;
        cols_ = cols;
        stride_ = cols;
        data_ = owned_.data();
    }
    // Row i of an owned block (Reset); concurrent calls for different rows are safe.
    void SetRow(std::size_t i, const Vector& row) {
        if (owner_ || static_cast<std::size_t>(row.size()) != cols_ || i >= rows_) {
            throw std::logic_error("RowBlock::SetRow: not a row of this block");
        }
        if (cols_ > 0) std::memcpy(owned_.data() + i * cols_, row.data(), cols_ * sizeof(float));
    }
    // Views `rows` rows of `cols` floats, row i at data + i * stride, which `owner` keeps alive.
    void View(const float* data, std::size_t rows, std::size_t cols, std::size_t stride,
              std::shared_ptr<const void> owner) {
        if (stride < cols) throw std::logic_error("RowBlock::View: rows overlap");
        owned_.clear();
        owner_ = std::move(owner);
        rows_ = rows;
        cols_ = cols;
        stride_ = stride;
        data_ = data;
    }
    // The rows as they lie in bytes `owner` keeps alive (row i's floats at bytes + i *
    // stride_bytes): viewed where they are aligned and owned, else copied into an owned block.
    void ViewOrCopy(const std::uint8_t* bytes, std::size_t rows, std::size_t cols,
                    std::size_t stride_bytes, std::shared_ptr<const void> owner) {
        const bool viewable = owner && stride_bytes % sizeof(float) == 0 &&
                              reinterpret_cast<std::uintptr_t>(bytes) % alignof(float) == 0;
        if (viewable) {
            View(reinterpret_cast<const float*>(bytes), rows, cols, stride_bytes / sizeof(float),
                 std::move(owner));
            return;
        }
        Reset(rows, cols);
        for (std::size_t i = 0; i < rows && cols > 0; ++i) {
            std::memcpy(owned_.data() + i * cols, bytes + i * stride_bytes, cols * sizeof(float));
        }
    }

  private:
    std::vector<float> owned_;
    std::shared_ptr<const void> owner_;  // set while the block views another owner's floats
    std::size_t rows_ = 0;
    std::size_t cols_ = 0;
    std::size_t stride_ = 0;
    const float* data_ = nullptr;
};

// Per category c and instance i: whole[c].Row(i), the representation (for hybrid its shared
// half) and specific[c].Row(i), hybrid's category-specific half (empty blocks for the other
// methods). A change marks what it invalidates dirty; WordMethod::Refresh recomputes it.
struct StoredRepresentations {
    std::vector<RowBlock> whole;
    std::vector<RowBlock> specific;
    std::vector<char> whole_dirty;     // per category
    std::vector<char> specific_dirty;  // per category
    bool all_dirty = true;             // the shared models changed: every whole[c] is dirty

    void AddCategory() {
        whole.emplace_back();
        specific.emplace_back();
        whole_dirty.push_back(1);
        specific_dirty.push_back(1);
    }
    void EraseCategory(int category) {
        whole.erase(whole.begin() + category);
        specific.erase(specific.begin() + category);
        whole_dirty.erase(whole_dirty.begin() + category);
        specific_dirty.erase(specific_dirty.begin() + category);
    }
    // `categories` empty categories, everything dirty.
    void Reset(std::size_t categories) {
        whole.assign(categories, {});
        specific.assign(categories, {});
        whole_dirty.assign(categories, 1);
        specific_dirty.assign(categories, 1);
        all_dirty = true;
    }
    void MarkClean() {
        std::fill(whole_dirty.begin(), whole_dirty.end(), 0);
        std::fill(specific_dirty.begin(), specific_dirty.end(), 0);
        all_dirty = false;
    }
};

}  // namespace oe3d::representation::detail
