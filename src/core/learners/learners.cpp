// The learner registry: a new learner is its own file plus one line in FRUSTUM3D_LEARNERS here.

#include <stdexcept>

#include "frustum3d/core/learners/learner.hpp"

namespace frustum3d {

// The registry: one line per learner, its kind and the functions that make and load it (defined
// in the learner's own file). The list is expanded twice: the declarations, then the table.
#define FRUSTUM3D_LEARNERS(LEARNER)                   \
    LEARNER("svr", MakeSvrLearner, LoadSvrLearner)    \
    LEARNER("gbdt", MakeGbdtLearner, LoadGbdtLearner) \
    LEARNER("mean", MakeMeanLearner, LoadMeanLearner) \
    /* a new learner: one line above this one */

#define FRUSTUM3D_DECLARE_LEARNER(kind, make, load)             \
    std::unique_ptr<Learner> make(const LearnerConfig& config); \
    std::unique_ptr<Learner> load(const Settings& settings, const Parameters& parameters);
FRUSTUM3D_LEARNERS(FRUSTUM3D_DECLARE_LEARNER)
#undef FRUSTUM3D_DECLARE_LEARNER

namespace {

struct LearnerEntry {
    const char* kind;
    std::unique_ptr<Learner> (*make)(const LearnerConfig&);
    std::unique_ptr<Learner> (*load)(const Settings&, const Parameters&);
};

#define FRUSTUM3D_LEARNER_ENTRY(kind, make, load) {kind, make, load},
constexpr LearnerEntry kLearners[] = {FRUSTUM3D_LEARNERS(FRUSTUM3D_LEARNER_ENTRY)};
#undef FRUSTUM3D_LEARNER_ENTRY
#undef FRUSTUM3D_LEARNERS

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
