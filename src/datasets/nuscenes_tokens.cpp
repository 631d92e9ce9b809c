// nuScenes tokens as 16 bytes: parsing, formatting, and the token tables of the loader.

#include <string>
#include <string_view>

#include "nuscenes_tables.hpp"

namespace frustum3d::nuscenes_internal {
namespace {

int HexDigit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
}

}  // namespace

bool ParseHexToken(std::string_view text, HexToken* token) {
    if (text.size() != 32) return false;
    uint64_t halves[2] = {0, 0};
    for (size_t i = 0; i < 32; ++i) {
        const int digit = HexDigit(text[i]);
        if (digit < 0) return false;
        halves[i / 16] = (halves[i / 16] << 4) | uint64_t(digit);
    }
    token->hi = halves[0];
    token->lo = halves[1];
    return true;
}

namespace {

std::string FormatHexToken(const HexToken& token) {
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string text(32, '0');
    for (int i = 0; i < 16; ++i) {
        text[size_t(15 - i)] = kDigits[(token.hi >> (4 * i)) & 0xF];
        text[size_t(31 - i)] = kDigits[(token.lo >> (4 * i)) & 0xF];
    }
    return text;
}

}  // namespace

uint32_t TokenList::Append(std::string_view token) {
    const auto index = uint32_t(keys_.size());
    HexToken key;
    if (!ParseHexToken(token, &key)) {
        other_.emplace(index, std::string(token));
        key = HexToken{};
    }
    keys_.push_back(key);
    return index;
}

std::string TokenList::Get(uint32_t index) const {
    if (!other_.empty()) {
        if (const auto it = other_.find(index); it != other_.end()) return it->second;
    }
    return FormatHexToken(keys_.at(index));
}

void TokenTable::Reserve(size_t n) {
    TokenList::Reserve(n);
    hex_index_.reserve(n);
}

uint32_t TokenTable::Insert(std::string_view token) {
    const auto index = uint32_t(keys_.size());
    HexToken key;
    if (ParseHexToken(token, &key)) {
        if (!hex_index_.emplace(key, index).second) return kNone;
    } else if (!other_index_.emplace(std::string(token), index).second) {
        return kNone;
    }
    Append(token);
    return index;
}

uint32_t TokenTable::Find(std::string_view token) const {
    HexToken key;
    if (ParseHexToken(token, &key)) {
        const auto it = hex_index_.find(key);
        return it == hex_index_.end() ? kNone : it->second;
    }
    const auto it = other_index_.find(token);
    return it == other_index_.end() ? kNone : it->second;
}

}  // namespace frustum3d::nuscenes_internal
