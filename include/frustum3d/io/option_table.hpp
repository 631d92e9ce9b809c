#pragma once
// The named options of a run beside the detector's (detector_options.hpp): the dataset, its
// proposals, detect's tracking and the commands' own, each once with its help text, its kind
// and the values it accepts. A table lives beside what it configures (DatasetOptionTable in
// datasets, ProposalSourceOptionTable in detectors2d, DetectOptionTable in workflows), with the
// function that reads its values into the library's options; the CLI makes its --name flags
// from the tables and the Python module's keyword arguments go through the same functions.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace frustum3d {

struct OptionSpec {
    enum class Kind { kText, kInt, kUnsigned, kNumber, kFlag, kList };
    enum class Check { kNone, kNonNegative, kPositive, kRange };
    enum class Path { kAny, kDirectory, kFile, kExisting };

    std::string name;  ///< "min-visibility": the CLI's --min-visibility
    std::string help;
    Kind kind = Kind::kText;
    std::string default_text;          ///< the default as help shows it (empty: not shown)
    std::vector<std::string> choices;  ///< the words accepted (empty: any)
    Check check = Check::kNone;
    double min = 0.0, max = 0.0;  ///< kRange: [min, max]
    bool finite = false;          ///< numbers: "nan" and "inf" refused
    Path path = Path::kAny;       ///< text: a path that must exist
    bool required = false;
    std::string excludes;  ///< the name of an option that may not be given with this one
};

/// The options given, by name: a value's text (a list's items; a flag's "true").
using OptionValues = std::map<std::string, std::vector<std::string>>;

OptionSpec TextOption(std::string name, std::string help, std::string default_text = {});
OptionSpec IntOption(std::string name, std::string help, std::string default_text = {},
                     OptionSpec::Check check = OptionSpec::Check::kNone);
OptionSpec UnsignedOption(std::string name, std::string help, std::string default_text = {});
OptionSpec NumberOption(std::string name, std::string help, std::string default_text = {},
                        OptionSpec::Check check = OptionSpec::Check::kNone);
OptionSpec FlagOption(std::string name, std::string help);
OptionSpec ListOption(std::string name, std::string help, std::string default_text = {});
OptionSpec ChoiceOption(std::string name, std::string help, std::vector<std::string> choices,
                        std::string default_text = {});
/// `spec` accepting [min, max] only.
OptionSpec InRange(OptionSpec spec, double min, double max, bool finite = false);
/// `spec` given always (required), or a path that must exist.
OptionSpec Required(OptionSpec spec);
OptionSpec ExistingPath(OptionSpec spec, OptionSpec::Path path);

/// A default as help shows it: 0.1 as "0.1", 2 as "2"; a list as "[a,b]".
std::string DefaultNumber(double value);
std::string DefaultList(const std::vector<std::string>& items);

bool Given(const OptionValues& values, const std::string& name);
/// The option's text, or `fallback` when it was not given.
std::string TextOf(const OptionValues& values, const std::string& name,
                   const std::string& fallback = {});
/// Numbers, parsed whole; std::invalid_argument names --name for text that is not one.
int64_t IntOf(const OptionValues& values, const std::string& name, int64_t fallback);
uint64_t UnsignedOf(const OptionValues& values, const std::string& name, uint64_t fallback);
double NumberOf(const OptionValues& values, const std::string& name, double fallback);
std::vector<std::string> ListOf(const OptionValues& values, const std::string& name,
                                const std::vector<std::string>& fallback = {});
bool FlagOf(const OptionValues& values, const std::string& name);

/// Refuses (std::invalid_argument naming --name) a name not in `table` or a value outside its
/// choices or range: the CLI's checks, for callers without CLI11 (Python).
void CheckOptionValues(const std::vector<OptionSpec>& table, const OptionValues& values);

}  // namespace frustum3d
