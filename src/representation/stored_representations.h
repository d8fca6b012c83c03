// Private to oe3d::representation: each stored instance's representation, as a method over
// shared words compares it, kept until what it was computed from changes.
#pragma once

#include <algorithm>
#include <vector>

#include "oe3d/core/types.h"

namespace oe3d::representation::detail {

// Per category c and instance i: whole[c][i], the representation (for hybrid its shared half)
// and specific[c][i], hybrid's category-specific half (empty lists for the other methods).
// A change marks what it invalidates dirty; WordMethod::Refresh recomputes it.
struct StoredRepresentations {
    std::vector<std::vector<Vector>> whole;
    std::vector<std::vector<Vector>> specific;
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
