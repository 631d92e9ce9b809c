#include "frustum3d/io/option_table.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "frustum3d/core/base/text.hpp"

namespace frustum3d {
namespace {

using Kind = OptionSpec::Kind;

OptionSpec Spec(std::string name, std::string help, Kind kind, std::string default_text) {
    OptionSpec spec;
    spec.name = std::move(name);
    spec.help = std::move(help);
    spec.kind = kind;
    spec.default_text = std::move(default_text);
    return spec;
}

[[noreturn]] void Refuse(const std::string& name, const std::string& text, const std::string& why) {
    throw std::invalid_argument("--" + name + " " + text + ": " + why);
}

// `text` read whole by `parse` (std::stod and kin); otherwise refused as not `what`.
template <typename Parse>
auto ParseWhole(const std::string& name, const std::string& text, const char* what, Parse parse) {
    size_t used = 0;
    decltype(parse(text, &used)) value{};
    try {
        value = parse(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != text.size()) Refuse(name, text, what);
    return value;
}

double ParseNumber(const std::string& name, const std::string& text) {
    return ParseWhole(name, text, "expected a number",
                      [](const std::string& t, size_t* used) { return std::stod(t, used); });
}

int64_t ParseInt(const std::string& name, const std::string& text) {
    return ParseWhole(name, text, "expected an integer", [](const std::string& t, size_t* used) {
        return int64_t(std::stoll(t, used));
    });
}

const std::string* Single(const OptionValues& values, const std::string& name) {
    const auto found = values.find(name);
    if (found == values.end() || found->second.empty()) return nullptr;
    return &found->second.back();  // the last given wins, as on a command line
}

void CheckValue(const OptionSpec& spec, const std::string& text) {
    if (!spec.choices.empty() &&
        std::find(spec.choices.begin(), spec.choices.end(), text) == spec.choices.end()) {
        Refuse(spec.name, text, "expected one of " + Join(spec.choices));
    }
    if (spec.kind != Kind::kInt && spec.kind != Kind::kUnsigned && spec.kind != Kind::kNumber) {
        return;
    }
    const double value = spec.kind == Kind::kNumber ? ParseNumber(spec.name, text)
                                                    : double(ParseInt(spec.name, text));
    if ((spec.finite || spec.check != OptionSpec::Check::kNone) && !std::isfinite(value)) {
        Refuse(spec.name, text, "expected a finite number");
    }
    if (spec.kind == Kind::kUnsigned && value < 0) Refuse(spec.name, text, "expected >= 0");
    switch (spec.check) {
        case OptionSpec::Check::kNone:
            break;
        case OptionSpec::Check::kNonNegative:
            if (value < 0) Refuse(spec.name, text, "expected >= 0");
            break;
        case OptionSpec::Check::kPositive:
            if (value <= 0) Refuse(spec.name, text, "expected > 0");
            break;
        case OptionSpec::Check::kRange:
            if (value < spec.min || value > spec.max) {
                Refuse(
                    spec.name, text,
                    "expected [" + DefaultNumber(spec.min) + ", " + DefaultNumber(spec.max) + "]");
            }
            break;
    }
}

}  // namespace

OptionSpec TextOption(std::string name, std::string help, std::string default_text) {
    return Spec(std::move(name), std::move(help), Kind::kText, std::move(default_text));
}

OptionSpec IntOption(std::string name, std::string help, std::string default_text,
                     OptionSpec::Check check) {
    OptionSpec spec = Spec(std::move(name), std::move(help), Kind::kInt, std::move(default_text));
    spec.check = check;
    return spec;
}

OptionSpec UnsignedOption(std::string name, std::string help, std::string default_text) {
    return Spec(std::move(name), std::move(help), Kind::kUnsigned, std::move(default_text));
}

OptionSpec NumberOption(std::string name, std::string help, std::string default_text,
                        OptionSpec::Check check) {
    OptionSpec spec =
        Spec(std::move(name), std::move(help), Kind::kNumber, std::move(default_text));
    spec.check = check;
    return spec;
}

OptionSpec FlagOption(std::string name, std::string help) {
    return Spec(std::move(name), std::move(help), Kind::kFlag, {});
}

OptionSpec ListOption(std::string name, std::string help, std::string default_text) {
    return Spec(std::move(name), std::move(help), Kind::kList, std::move(default_text));
}

OptionSpec ChoiceOption(std::string name, std::string help, std::vector<std::string> choices,
                        std::string default_text) {
    OptionSpec spec = TextOption(std::move(name), std::move(help), std::move(default_text));
    spec.choices = std::move(choices);
    return spec;
}

OptionSpec InRange(OptionSpec spec, double min, double max, bool finite) {
    spec.check = OptionSpec::Check::kRange;
    spec.min = min;
    spec.max = max;
    spec.finite = finite;
    return spec;
}

OptionSpec Required(OptionSpec spec) {
    spec.required = true;
    return spec;
}

OptionSpec ExistingPath(OptionSpec spec, OptionSpec::Path path) {
    spec.path = path;
    return spec;
}

std::string DefaultNumber(double value) {
    std::ostringstream text;  // as CLI11 writes a default
    text << value;
    return text.str();
}

std::string DefaultList(const std::vector<std::string>& items) {
    std::string text = "[";  // appended: GCC 12's -Wrestrict misfires on "[" + std::string
    text += Join(items, ",");
    text += ']';
    return text;
}

bool Given(const OptionValues& values, const std::string& name) { return values.count(name) > 0; }

std::string TextOf(const OptionValues& values, const std::string& name,
                   const std::string& fallback) {
    const std::string* text = Single(values, name);
    return text != nullptr ? *text : fallback;
}

int64_t IntOf(const OptionValues& values, const std::string& name, int64_t fallback) {
    const std::string* text = Single(values, name);
    return text != nullptr ? ParseInt(name, *text) : fallback;
}

uint64_t UnsignedOf(const OptionValues& values, const std::string& name, uint64_t fallback) {
    const std::string* text = Single(values, name);
    if (text == nullptr) return fallback;
    if (text->starts_with('-')) Refuse(name, *text, "expected an unsigned integer");
    return ParseWhole(
        name, *text, "expected an unsigned integer",
        [](const std::string& t, size_t* used) { return uint64_t(std::stoull(t, used)); });
}

double NumberOf(const OptionValues& values, const std::string& name, double fallback) {
    const std::string* text = Single(values, name);
    return text != nullptr ? ParseNumber(name, *text) : fallback;
}

std::vector<std::string> ListOf(const OptionValues& values, const std::string& name,
                                const std::vector<std::string>& fallback) {
    const auto found = values.find(name);
    return found != values.end() ? found->second : fallback;
}

bool FlagOf(const OptionValues& values, const std::string& name) {
    const std::string* text = Single(values, name);
    return text != nullptr && *text != "false";
}

void CheckOptionValues(const std::vector<OptionSpec>& table, const OptionValues& values) {
    for (const auto& [name, texts] : values) {
        const auto spec = std::find_if(table.begin(), table.end(),
                                       [&name](const OptionSpec& s) { return s.name == name; });
        if (spec == table.end()) throw std::invalid_argument("no option --" + name);
        for (const std::string& text : texts) CheckValue(*spec, text);
    }
}

}  // namespace frustum3d
