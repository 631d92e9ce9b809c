#include "frustum3d/core/base/text.hpp"

namespace frustum3d {

std::string Join(const std::vector<std::string>& items, std::string_view separator,
                 size_t max_items) {
    std::string out;
    for (size_t i = 0; i < items.size(); ++i) {
        if (max_items != 0 && i == max_items) {
            out += ", ... (" + std::to_string(items.size()) + " in all)";
            break;
        }
        if (i > 0) out += separator;
        out += items[i];
    }
    return out;
}

std::string_view Trim(std::string_view text) {
    constexpr std::string_view kSpace = " \t\r\n";
    const size_t first = text.find_first_not_of(kSpace);
    if (first == std::string_view::npos) return {};
    const size_t last = text.find_last_not_of(kSpace);
    return text.substr(first, last - first + 1);
}

std::vector<std::string> SplitList(std::string_view text, char separator) {
    std::vector<std::string> items;
    while (true) {
        const size_t end = text.find(separator);
        const std::string_view item = Trim(text.substr(0, end));
        if (!item.empty()) items.emplace_back(item);
        if (end == std::string_view::npos) return items;
        text.remove_prefix(end + 1);
    }
}

}  // namespace frustum3d
