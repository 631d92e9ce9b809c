#include "frustum3d/datasets/plausibility.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "frustum3d/io/errors.hpp"

namespace frustum3d {
namespace {

std::string Format(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
    char buffer[256];
    std::snprintf(buffer, sizeof buffer, format, a, b, c, d);
    return buffer;
}

const char* KindName(ImplausibleKind kind) {
    switch (kind) {
        case ImplausibleKind::kBoxSize:
            return "box size (max_box_side, max_box_height) skipped";
        case ImplausibleKind::kRange:
            return "range (max_range) skipped";
        case ImplausibleKind::kCalibration:
            return "principal point outside the image (principal_point_margin) kept";
        case ImplausibleKind::kNone:
            break;
    }
    return "other";
}

}  // namespace

void CheckPlausibilityLimits(const PlausibilityLimits& limits) {
    const std::pair<const char*, double> values[] = {
        {"max_box_side", limits.max_box_side},
        {"max_box_height", limits.max_box_height},
        {"max_range", limits.max_range},
        {"max_ego_speed", limits.max_ego_speed},
        {"ego_pose_slack", limits.ego_pose_slack},
        {"principal_point_margin", limits.principal_point_margin}};
    for (const auto& [name, value] : values) {
        if (!(value > 0.0) || !std::isfinite(value)) {
            throw std::invalid_argument(std::string("PlausibilityLimits.") + name +
                                        " must be a positive finite number");
        }
    }
}

std::string ImplausibleBoxProblem(const Box3D& box, const PlausibilityLimits& limits,
                                  ImplausibleKind* kind) {
    ImplausibleKind found = ImplausibleKind::kNone;
    std::string problem;
    const std::string size = Format("box %.2f x %.2f x %.2f m (w x l x h)", box.w, box.l, box.h);
    const double range = std::hypot(box.center.x(), box.center.y());
    if (!(box.w <= limits.max_box_side && box.l <= limits.max_box_side)) {
        found = ImplausibleKind::kBoxSize;
        problem = size + Format(": a side over %g m (max_box_side)", limits.max_box_side);
    } else if (!(box.h <= limits.max_box_height)) {
        found = ImplausibleKind::kBoxSize;
        problem = size + Format(": higher than %g m (max_box_height)", limits.max_box_height);
    } else if (!(range <= limits.max_range)) {
        found = ImplausibleKind::kRange;
        problem = Format("box centre %.1f m from the LiDAR, farther than %g m (max_range)", range,
                         limits.max_range);
    }
    if (kind != nullptr) *kind = found;
    return problem;
}

std::string PrincipalPointProblem(const Eigen::Matrix3d& K, int width, int height,
                                  const PlausibilityLimits& limits) {
    const double m = limits.principal_point_margin;
    const double cx = K(0, 2), cy = K(1, 2);
    const bool inside = cx >= -m * width && cx <= (1.0 + m) * width && cy >= -m * height &&
                        cy <= (1.0 + m) * height;
    if (inside) return {};
    return Format("principal point (%.1f, %.1f) px is far outside the %g x %g image", cx, cy,
                  double(width), double(height)) +
           Format(
               " (allowed: within %g of its width and height beyond the border, "
               "principal_point_margin)",
               m);
}

void CheckPrincipalPoint(const Eigen::Matrix3d& K, int width, int height,
                         const PlausibilityLimits& limits, const std::string& path,
                         const std::string& record) {
    const std::string problem = PrincipalPointProblem(K, width, height, limits);
    if (!problem.empty()) throw DatasetError(path, record + ": " + problem);
}

std::string EgoJumpProblem(const Eigen::Vector3d& from, int64_t from_us, const Eigen::Vector3d& to,
                           int64_t to_us, const PlausibilityLimits& limits) {
    const double distance = (to - from).norm();
    const double seconds = std::abs(double(to_us - from_us)) * 1e-6;
    if (distance <= limits.max_ego_speed * seconds + limits.ego_pose_slack) return {};
    return Format("the ego moves %.1f m in %.3f s", distance, seconds) +
           (seconds > 0.0 ? Format(" (%.0f m/s", distance / seconds) : std::string(" (")) +
           Format("; at most max_ego_speed %g m/s x dt + ego_pose_slack %g m)",
                  limits.max_ego_speed, limits.ego_pose_slack);
}

void SkipLog::Note(const std::string& file, const std::string& record, ImplausibleKind kind,
                   const std::string& problem) {
    const std::lock_guard<std::mutex> lock(mutex_);
    skipped_[file][record] = Entry{kind, problem};
}

size_t SkipLog::Count(ImplausibleKind kind) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    size_t count = 0;
    for (const auto& [file, records] : skipped_) {
        for (const auto& [record, entry] : records) {
            count += kind == ImplausibleKind::kNone || entry.kind == kind ? 1 : 0;
        }
    }
    return count;
}

std::vector<std::string> SkipLog::Summary() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> lines;
    for (const auto& [file, records] : skipped_) {
        if (records.empty()) continue;
        std::map<ImplausibleKind, size_t> counts;
        for (const auto& [record, entry] : records) ++counts[entry.kind];
        std::string line = "impossible values in " + std::to_string(records.size()) +
                           (records.size() == 1 ? " record of " : " records of ") + file + ":";
        const char* separator = " ";
        for (const auto& [kind, count] : counts) {
            line += separator + std::to_string(count) + " " + KindName(kind);
            separator = ", ";
        }
        size_t named = 0;
        for (const auto& [record, entry] : records) {
            if (named++ == kNamed) {
                line += "; ... (" + std::to_string(records.size() - kNamed) + " more)";
                break;
            }
            line += (named == 1 ? "; e.g. " : "; ") + record + ": " + entry.problem;
        }
        lines.push_back(std::move(line));
    }
    return lines;
}

SkipLog& ProcessSkipLog() {
    static SkipLog log;
    return log;
}

}  // namespace frustum3d
