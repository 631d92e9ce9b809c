// The learner registry: a new learner is its own file plus one line here.

#include <stdexcept>

#include "frustum3d/core/learners/learner.hpp"

namespace frustum3d {

// Defined in each learner's own file.
std::unique_ptr<Learner> MakeSvrLearner(const LearnerConfig& config);
std::unique_ptr<Learner> LoadSvrLearner(const Settings& settings, const Parameters& parameters);
std::unique_ptr<Learner> MakeGbdtLearner(const LearnerConfig& config);
std::unique_ptr<Learner> LoadGbdtLearner(const Settings& settings, const Parameters& parameters);
std::unique_ptr<Learner> MakeMeanLearner(const LearnerConfig& config);
std::unique_ptr<Learner> LoadMeanLearner(const Settings& settings, const Parameters& parameters);

namespace {

struct LearnerEntry {
    const char* kind;
    std::unique_ptr<Learner> (*make)(const LearnerConfig&);
    std::unique_ptr<Learner> (*load)(const Settings&, const Parameters&);
};

constexpr LearnerEntry kLearners[] = {
    {"svr", MakeSvrLearner, LoadSvrLearner},
    {"gbdt", MakeGbdtLearner, LoadGbdtLearner},
    {"mean", MakeMeanLearner, LoadMeanLearner},
};

const LearnerEntry& Find(const std::string& kind) {
    for (const LearnerEntry& entry : kLearners) {
        if (kind == entry.kind) return entry;
    }
    std::string known;
    for (const LearnerEntry& entry : kLearners)
        known += std::string(known.empty() ? "" : ", ") + entry.kind;
    throw std::invalid_argument("unknown learner '" + kind + "' (known: " + known + ")");
}

}  // namespace

std::vector<std::string> LearnerKinds() {
    std::vector<std::string> kinds;
    for (const LearnerEntry& entry : kLearners) kinds.push_back(entry.kind);
    return kinds;
}

std::unique_ptr<Learner> MakeLearner(const LearnerConfig& config) {
    return Find(config.kind).make(config);
}

std::unique_ptr<Learner> LoadLearner(const std::string& kind, const Settings& settings,
                                     const Parameters& parameters) {
    return Find(kind).load(settings, parameters);
}

}  // namespace frustum3d
