#include "frustum3d/datasets/dataset.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/datasets/nuscenes.hpp"

namespace frustum3d {

const std::vector<std::string>& TimePartNames() {
    static const std::vector<std::string> names = {"train", "test", "val-train", "val-test"};
    return names;
}

std::pair<size_t, size_t> TimePartRange(size_t samples, const TimePart& time) {
    if (time.part.empty()) return {0, samples};
    if (time.from_scene_start) {
        TimePart part = time;
        part.from_scene_start = false;
        return {0, TimePartRange(samples, part).second};
    }
    if (!(time.train_fraction > 0.0 && time.train_fraction < 1.0) || time.gap < 0) {
        throw std::invalid_argument(
            "time part: the train fraction must be in (0, 1), the gap >= 0");
    }
    auto split = [&](size_t begin, size_t end, bool train) -> std::pair<size_t, size_t> {
        const size_t n = end - begin;
        const size_t train_end = begin + size_t(std::floor(time.train_fraction * double(n)));
        if (train) return {begin, train_end};
        return {std::min(end, train_end + size_t(time.gap)), end};
    };
    if (time.part == "train") return split(0, samples, true);
    if (time.part == "test") return split(0, samples, false);
    const auto [train_begin, train_end] = split(0, samples, true);
    if (time.part == "val-train") return split(train_begin, train_end, true);
    if (time.part == "val-test") return split(train_begin, train_end, false);
    throw std::invalid_argument("unknown time part '" + time.part +
                                "' (train, test, val-train, val-test)");
}

const SkipLog& Dataset::Skipped() const {
    static const SkipLog none;
    return none;
}

std::unique_ptr<Dataset> OpenDataset(const std::string& name, const std::string& dataroot,
                                     const DatasetOptions& options) {
    if (name == "kitti") return std::make_unique<KittiDataset>(dataroot, options);
    if (name == "nuscenes") return std::make_unique<NuScenesDataset>(dataroot, options);
    throw std::invalid_argument("unknown dataset '" + name + "' (expected kitti or nuscenes)");
}

}  // namespace frustum3d
