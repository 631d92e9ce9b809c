#pragma once
// Small string helpers shared by every layer (lists in messages and options).

#include <string>
#include <string_view>
#include <vector>

namespace frustum3d {

/// The items joined by `separator`; with `max_items` > 0, at most that many, then
/// ", ... (N in all)".
std::string Join(const std::vector<std::string>& items, std::string_view separator = ", ",
                 size_t max_items = 0);

/// `text` without leading and trailing spaces, tabs, carriage returns and newlines.
std::string_view Trim(std::string_view text);

/// The trimmed, non-empty items of a `separator`-separated list ("a, b,,c" -> a, b, c).
std::vector<std::string> SplitList(std::string_view text, char separator = ',');

}  // namespace frustum3d
