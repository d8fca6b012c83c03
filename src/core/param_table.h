// Parameter structs described by one table each (MethodParams, FeatureParams, AgentParams): a
// row per field holds its name, its text form, how to read that back and its check, and the
// struct's Fields(), Set() and Validate() are the table's, so that a new field is one row.
// Enum fields name their values through one EnumName table per enum.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "oe3d/core/error.h"
#include "oe3d/core/text.h"

namespace oe3d::detail {

// The text name of one value of an enum; an enum's names are an array of these, in the order
// their lists are printed.
template <typename E>
struct EnumName {
    E value;
    const char* name;
};

// The name of `value` (the first name for a value that has none: an enum out of range).
template <typename E, std::size_t N>
const char* NameOf(const EnumName<E> (&names)[N], E value) {
    for (const auto& entry : names) {
        if (entry.value == value) return entry.name;
    }
    return names[0].name;
}

template <typename E, std::size_t N>
bool IsNamed(const EnumName<E> (&names)[N], E value) {
    for (const auto& entry : names) {
        if (entry.value == value) return true;
    }
    return false;
}

// "a, b or c".
template <typename E, std::size_t N>
std::string NameList(const EnumName<E> (&names)[N]) {
    std::string list;
    for (std::size_t i = 0; i < N; ++i) {
        if (i > 0) list += i + 1 == N ? " or " : ", ";
        list += names[i].name;
    }
    return list;
}

// The value named `text`; InvalidArgument("<what>: 'text' is not a, b or c") for another.
template <typename E, std::size_t N>
E ParseName(const EnumName<E> (&names)[N], std::string_view what, std::string_view text) {
    for (const auto& entry : names) {
        if (text == entry.name) return entry.value;
    }
    throw InvalidArgument(std::string(what) + ": " + Quoted(text) + " is not " + NameList(names));
}

inline constexpr EnumName<bool> kBoolNames[] = {{true, "true"}, {false, "false"}};

// A check on a value of type T: `holds` is true for a valid value, `must` says what a valid
// value is ("must be in 1..100000").
template <typename T>
struct Rule {
    std::function<bool(T)> holds;
    std::string must;
};

// A check on values of a numeric type.
template <typename T>
Rule<T> InRange(T lo, T hi) {
    return {[lo, hi](T v) { return v >= lo && v <= hi; },
            "must be in " + std::to_string(lo) + ".." + std::to_string(hi)};
}
template <typename T>
Rule<T> AtLeast(T lo, std::string must) {
    return {[lo](T v) { return v >= lo; }, std::move(must)};
}

// One field of parameter struct P. `what` is the table's "<kind> parameter <name>" for
// messages; `check` throws InvalidArgument naming the field (empty: every value that parses).
// `Meta` is what else a table records per field (MethodParams: which methods read it).
template <typename P, typename Meta = std::nullptr_t>
struct Param {
    std::string name;
    std::function<std::string(const P&)> get;
    std::function<void(P&, std::string_view text, const std::string& what)> set;
    std::function<void(const P&, const std::string& what)> check;
    Meta meta{};
};

// How a failed check names the field: "<what>: <must>", or with the value shown,
// "<what> = <value>: <must>" (FeatureParams' messages).
enum class ShowValue { kNo, kYes };

template <typename P, typename Meta = std::nullptr_t>
class ParamTable {
  public:
    using Row = Param<P, Meta>;

    // `kind` starts every message ("method parameter").
    ParamTable(std::string kind, std::vector<Row> rows) : kind_(std::move(kind)), rows_(rows) {}

    // Every field as (name, text), in row order.
    std::vector<std::pair<std::string, std::string>> Fields(const P& params) const {
        std::vector<std::pair<std::string, std::string>> fields;
        fields.reserve(rows_.size());
        for (const auto& row : rows_) fields.emplace_back(row.name, row.get(params));
        return fields;
    }
    // Sets field `name` from its text form and returns true; false (nothing changed) when no
    // row has that name. InvalidArgument for a value that does not parse.
    bool Set(P& params, std::string_view name, std::string_view text) const {
        const Row* row = Find(name);
        if (row == nullptr) return false;
        row->set(params, text, What(row->name));
        return true;
    }
    // Every row's check, in row order.
    void Validate(const P& params) const {
        for (const auto& row : rows_) {
            if (row.check) row.check(params, What(row.name));
        }
    }
    const Row* Find(std::string_view name) const {
        for (const auto& row : rows_) {
            if (row.name == name) return &row;
        }
        return nullptr;
    }
    const std::vector<Row>& rows() const { return rows_; }
    // "<kind> <name>", as messages name a field.
    std::string What(std::string_view name) const { return kind_ + " " + std::string(name); }
    [[noreturn]] void Unknown(std::string_view name) const {
        throw InvalidArgument(What(name) + ": no such parameter");
    }

  private:
    std::string kind_;
    std::vector<Row> rows_;
};

// Row builders: each makes the row of one member of P.

template <typename T>
std::string NumberForm(T value) {
    if constexpr (std::is_floating_point_v<T>) {
        return NumberText(value);
    } else {
        return std::to_string(value);
    }
}

// A number, checked by `rule` when it has one.
template <typename P, typename T, typename Meta = std::nullptr_t>
Param<P, Meta> Number(std::string name, T P::*member, std::type_identity_t<Rule<T>> rule = {},
                      Meta meta = {}, ShowValue show = ShowValue::kNo) {
    Param<P, Meta> row{std::move(name),
                       [member](const P& p) { return NumberForm(p.*member); },
                       [member](P& p, std::string_view text, const std::string& what) {
                           p.*member = ParseNumber<T>(what, text);
                       },
                       {},
                       std::move(meta)};
    if (rule.holds) {
        row.check = [member, rule, show](const P& p, const std::string& what) {
            if (rule.holds(p.*member)) return;
            const std::string shown =
                show == ShowValue::kYes ? " = " + NumberForm(p.*member) : std::string();
            throw InvalidArgument(what + shown + ": " + rule.must);
        };
    }
    return row;
}

// A value of an enum (or bool) named by `names`; the check refuses a value without a name.
template <typename P, typename E, std::size_t N, typename Meta = std::nullptr_t>
Param<P, Meta> Choice(std::string name, E P::*member, const EnumName<E> (&names)[N],
                      Meta meta = {}) {
    return {std::move(name), [member, &names](const P& p) { return NameOf(names, p.*member); },
            [member, &names](P& p, std::string_view text, const std::string& what) {
                p.*member = ParseName(names, what, text);
            },
            [member, &names](const P& p, const std::string& what) {
                if (!IsNamed(names, p.*member)) throw InvalidArgument(what + ": unknown value");
            },
            std::move(meta)};
}

// A text field, taken as given; `check` (when given) throws for a value that cannot work.
template <typename P, typename Meta = std::nullptr_t>
Param<P, Meta> Text(std::string name, std::string P::*member,
                    std::function<void(const P&, const std::string&)> check = {}, Meta meta = {}) {
    return {std::move(name), [member](const P& p) { return p.*member; },
            [member](P& p, std::string_view text, const std::string&) {
                p.*member = std::string(text);
            },
            std::move(check), std::move(meta)};
}

}  // namespace oe3d::detail
