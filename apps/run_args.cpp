#include "run_args.hpp"

#include <algorithm>

#include "frustum3d/io/config_json.hpp"
#include "frustum3d/workflows/run_options.hpp"

namespace frustum3d::cli {
void DetectorArgs::Register(CLI::App* command) {
    command->add_flag("--paper", paper,
                      "The paper's method exactly: largest cluster, absolute centre, raw yaw, ESF "
                      "with 20000 samples (the options below, when given, change it)");
    const std::vector<DetectorOption>& table = DetectorOptions();
    named_.resize(table.size());
    for (size_t i = 0; i < table.size(); ++i) {
        const DetectorOption& option = table[i];
        Named& named = named_[i];
        named.option = &option;
        const std::string flag = "--" + option.name;
        if (option.IsFlag()) {
            named.cli = command->add_flag(flag, option.help);
        } else {
            named.cli = command->add_option(flag, named.text, option.help)
                            ->default_str(DefaultText(option))
                            ->type_name(ValueKind(option));
            if (!option.choices.empty()) named.cli->check(CLI::IsMember(option.choices));
            named.cli->check([&option](const std::string& text) { return Refusal(option, text); });
        }
        named.cli->group(GroupTitle(option.group));
    }
    command
        ->add_flag("--shared-model", shared_model,
                   "One model for every class of --classes (the paper) instead of one model per "
                   "class")
        ->group(GroupTitle(DetectorOption::Group::kModels));
    command->add_option("--set", settings,
                        "Any detector setting by its path in the model file's \"config\", e.g. "
                        "--set ground/local/cell_size=4 or --set regression/learner/svr/C=2 "
                        "(repeatable; applied after the options above; values are JSON, or names)");
}

std::vector<std::pair<std::string, std::string>> DetectorArgs::GivenOptions() const {
    std::vector<std::pair<std::string, std::string>> given;
    for (const Named& named : named_) {
        if (named.cli->count() > 0) given.emplace_back(named.option->name, named.text);
    }
    return given;
}

DetectorConfig DetectorArgs::ToConfig(int threads, const std::vector<std::string>& classes) const {
    DetectorConfig config = WithSettings(ConfigOfOptions(paper, GivenOptions()), settings);
    if (!shared_model) config.classes = classes;
    config.regression.threads = threads;
    CheckDetectorConfig(config);  // the library's rules, before any data is read
    return config;
}

std::vector<std::string> DetectorArgs::StoreSettings() const {
    if (paper) throw CLI::ValidationError("--paper", "is fixed by the observation store");
    if (shared_model) throw CLI::ValidationError("--shared-model", "is fixed by the store");
    for (const Named& named : named_) {
        if (named.cli->count() > 0 && !IsTrainingSetting(named.option->path)) {
            throw CLI::ValidationError("--" + named.option->name,
                                       "is fixed by the observation store (steps 1-3 ran with "
                                       "it): observe again to change it");
        }
    }
    std::vector<std::string> assignments;
    for (const auto& [name, text] : GivenOptions()) {
        assignments.push_back(AssignmentOf(DetectorOptionNamed(name), text));
    }
    assignments.insert(assignments.end(), settings.begin(), settings.end());
    return assignments;
}

void RunArgs::Register(CLI::App* command) {
    data.Register(command, {"car"}, "of the objects");
    data.flags.Add(command, RunOptionTable());
}

}  // namespace frustum3d::cli
