#include "common.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "frustum3d/datasets/dataset_options.hpp"
#include "frustum3d/detectors2d/proposal_source_options.hpp"
#include "frustum3d/proposals/proposal_options.hpp"
#include "frustum3d/workflows/run_options.hpp"

namespace frustum3d::cli {
namespace {

using Kind = OptionSpec::Kind;

// Refuses "nan" and "inf", which CLI11's Range and NonNegativeNumber let through (a NaN fails
// both of Range's comparisons).
const CLI::Validator& FiniteNumber() {
    static const CLI::Validator validator(
        [](std::string& text) {
            double value = 0.0;
            const bool number = CLI::detail::lexical_cast(text, value);
            return number && std::isfinite(value) ? std::string()
                                                  : "expected a finite number, got " + text;
        },
        "FINITE");
    return validator;
}

CLI::Option* AddBound(CLI::App* command, const std::string& flag, OptionFlags::Bound* bound) {
    const std::string& help = bound->spec.help;
    switch (bound->spec.kind) {
        case Kind::kInt:
            return command->add_option(flag, bound->integer, help);
        case Kind::kUnsigned:
            return command->add_option(flag, bound->whole, help);
        case Kind::kNumber:
            return command->add_option(flag, bound->number, help);
        case Kind::kList:
            return command->add_option(flag, bound->list, help)->delimiter(',');
        default:
            return command->add_option(flag, bound->text, help);
    }
}

}  // namespace

void OptionFlags::Add(CLI::App* command, const std::vector<OptionSpec>& table) {
    for (const OptionSpec& spec : table) {
        Bound& bound = bound_.emplace_back();
        bound.spec = spec;
        const std::string flag = "--" + spec.name;
        if (spec.kind == Kind::kFlag) {
            bound.option = command->add_flag(flag, bound.flag, spec.help);
            continue;
        }
        CLI::Option* option = bound.option = AddBound(command, flag, &bound);
        if (!spec.choices.empty()) option->check(CLI::IsMember(spec.choices));
        if (spec.path == OptionSpec::Path::kDirectory) option->check(CLI::ExistingDirectory);
        if (spec.path == OptionSpec::Path::kFile) option->check(CLI::ExistingFile);
        if (spec.path == OptionSpec::Path::kExisting) option->check(CLI::ExistingPath);
        if (spec.check == OptionSpec::Check::kNonNegative) option->check(CLI::NonNegativeNumber);
        if (spec.check == OptionSpec::Check::kPositive) option->check(CLI::PositiveNumber);
        if (spec.check == OptionSpec::Check::kRange && spec.kind == Kind::kNumber) {
            const CLI::Validator range = CLI::Range(spec.min, spec.max);
            option->check(spec.finite ? range & FiniteNumber() : range);
        } else if (spec.check == OptionSpec::Check::kRange) {
            option->check(CLI::Range(int(spec.min), int(spec.max)));
        }
        if (!spec.default_text.empty()) option->default_str(spec.default_text);
        if (spec.required) option->required();
        if (!spec.excludes.empty()) option->excludes("--" + spec.excludes);
    }
}

OptionValues OptionFlags::Values() const {
    OptionValues values;
    for (const Bound& bound : bound_) {
        if (bound.option->count() == 0) continue;
        std::vector<std::string>& texts = values[bound.spec.name];
        char number[32];
        switch (bound.spec.kind) {
            case Kind::kText:
                texts = {bound.text};
                break;
            case Kind::kInt:
                texts = {std::to_string(bound.integer)};
                break;
            case Kind::kUnsigned:
                texts = {std::to_string(bound.whole)};
                break;
            case Kind::kNumber:
                std::snprintf(number, sizeof(number), "%.17g", bound.number);
                texts = {number};
                break;
            case Kind::kFlag:
                texts = {bound.flag ? "true" : "false"};
                break;
            case Kind::kList:
                texts = bound.list;
                break;
        }
    }
    return values;
}

void DatasetFlags::Register(CLI::App* command, const std::vector<std::string>& classes,
                            const std::string& purpose) {
    RegisterDataset(command, classes);
    RegisterSources(command, purpose);
}

void DatasetFlags::RegisterDataset(CLI::App* command, const std::vector<std::string>& classes) {
    flags.Add(command, DatasetOptionTable(true, classes));
    flags.Add(command, GtProposalOptionTable());
    classes_ = classes;
}

void DatasetFlags::RegisterSources(CLI::App* command, const std::string& purpose) {
    flags.Add(command, ProposalSourceOptionTable(purpose));
}

DatasetRun DatasetFlags::Run(std::unique_ptr<ProposalSource>* source, bool always_source) const {
    const OptionValues values = flags.Values();
    DatasetOptions base;
    base.filter.classes = classes_;
    DatasetRun run = DatasetRunOf(values, base);
    const ProposalSourceOptions options = ProposalSourceOptionsOf(values, run.proposals);
    if (always_source || options.kind != ProposalKind::kGroundTruth) {
        *source = MakeProposalSource(options);
        run.source = source->get();
    }
    return run;
}

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)), enabled_(::isatty(STDERR_FILENO) == 1) {}

ProgressBar::~ProgressBar() {
    if (enabled_ && last_permille_ >= 0) std::fputc('\n', stderr);
}

void ProgressBar::Update(size_t done, size_t total) {
    if (!enabled_ || total == 0) return;
    const int permille = int(1000 * done / total);
    if (permille == last_permille_) return;
    last_permille_ = permille;
    constexpr int kWidth = 40;
    const int filled = permille * kWidth / 1000;
    std::fprintf(stderr, "\r%s [%.*s%*s] %zu/%zu", label_.c_str(), filled,
                 "########################################", kWidth - filled, "", done, total);
    std::fflush(stderr);
}

std::function<void(size_t, size_t)> ProgressBar::Callback() {
    return [this](size_t done, size_t total) { Update(done, total); };
}

}  // namespace frustum3d::cli
