// Feature stages per object: ESF on car-like clusters of 100-5000 points at 1000-20000 triplets
// (with the descriptor's sampling error as a counter), the 22 statistics, the raw features, the
// fitted transform of one object, and the fit on a training split.
//
// noise_l1 = L1 distance of the descriptor from a 200 000-triplet reference of the same cluster
// (PCL's ESF sums to 1, so 0.1 is 5 % of the mass misplaced).
// BM_PcaScoreNoise/samples is an experiment, not a cost (its time is meaningless): the kPaper
// extractor is fitted on 200 varied objects (cars, pedestrians, cyclists at 8-38 m), and 40 other
// objects are described with 8 seeds each. noise_fraction = the seed-to-seed variance of the 20
// PCA scores over their training variance: how much of what the regressors see is sampling noise.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "frustum3d/core/features/features.hpp"
#include "frustum3d/core/features/statistics_features.hpp"

namespace frustum3d {
namespace {

// A car 15 m ahead seen by a 64-beam LiDAR: the rear and left faces and a little of the roof,
// on scan rings about 9 cm apart, with 1 cm range noise.
Points CarCluster(int n, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::normal_distribution<float> noise(0.0f, 0.01f);
    const float length = 4.5f;
    const float width = 1.8f;
    const float height = 1.5f;
    const float ring = 0.09f;
    Points points(3, n);
    for (int i = 0; i < n; ++i) {
        const float z = ring * std::floor(unit(rng) * height / ring);
        const float pick = unit(rng) * (length + width + 0.3f);
        Eigen::Vector3f p;
        if (pick < width) {
            p = {15.0f, -width / 2 + pick, z};  // rear face
        } else if (pick < width + length) {
            p = {15.0f + pick - width, -width / 2, z};  // left face
        } else {
            p = {15.0f + length * unit(rng) * 0.3f, -width / 2 + width * unit(rng), height};
        }
        points.col(i) = p + Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
    }
    return points;
}

const Eigen::VectorXf& Reference(int n) {
    static std::map<int, Eigen::VectorXf> cache;
    auto it = cache.find(n);
    if (it == cache.end()) {
        EsfConfig config;
        config.samples = 200000;
        it = cache.emplace(n, ComputeEsf(CarCluster(n, 1), config)).first;
    }
    return it->second;
}

void BM_Esf(benchmark::State& state) {
    const int n = int(state.range(0));
    const Points cluster = CarCluster(n, 1);
    EsfConfig config;
    config.samples = int(state.range(1));
    config.grid = int(state.range(2));
    EsfWorkspace workspace;
    Eigen::VectorXf out(kEsfSize);
    ComputeEsf(cluster, config, &workspace, out);
    // The reference is PCL's grid; other grids only report their speed.
    const float noise = config.grid == 64 ? (out - Reference(n)).cwiseAbs().sum() : 0.0f;
    for (auto _ : state) {
        ComputeEsf(cluster, config, &workspace, out);
        benchmark::DoNotOptimize(out.data());
    }
    state.counters["noise_l1"] = noise;
    state.counters["points"] = n;
    state.counters["samples"] = config.samples;
    state.counters["grid"] = config.grid;
}
BENCHMARK(BM_Esf)
    ->ArgsProduct({{100, 500, 1000, 2000, 5000}, {1000, 2000, 5000, 20000}, {64}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Esf)
    ->ArgsProduct({{500, 2000}, {250, 500, 2000}, {16, 32, 64}})
    ->Unit(benchmark::kMillisecond);

void BM_Statistics(benchmark::State& state) {
    const Points cluster = CarCluster(int(state.range(0)), 2);
    StatisticsWorkspace workspace;
    Eigen::VectorXd out(kStatisticsSize);
    for (auto _ : state) {
        ComputeStatistics(cluster, &workspace, out);
        benchmark::DoNotOptimize(out.data());
    }
}
BENCHMARK(BM_Statistics)->Arg(100)->Arg(1000)->Arg(5000)->Unit(benchmark::kMicrosecond);

FeatureExtractor Fitted(int samples) {
    FeatureConfig config;
    config.esf.samples = samples;
    FeatureExtractor extractor(config);
    FeatureWorkspace workspace;
    Eigen::MatrixXd raw(200, extractor.RawSize());
    for (int i = 0; i < raw.rows(); ++i) {
        raw.row(i) = extractor.RawFeatures(CarCluster(300 + 7 * i, uint64_t(i)), &workspace);
    }
    extractor.Fit(raw);
    return extractor;
}

void BM_RawFeatures(benchmark::State& state) {
    FeatureConfig config;
    config.esf.samples = int(state.range(1));
    const FeatureExtractor extractor(config);
    const Points cluster = CarCluster(int(state.range(0)), 3);
    FeatureWorkspace workspace;
    Eigen::VectorXd raw(extractor.RawSize());
    for (auto _ : state) {
        extractor.RawFeatures(cluster, &workspace, raw);
        benchmark::DoNotOptimize(raw.data());
    }
}
BENCHMARK(BM_RawFeatures)->ArgsProduct({{1000}, {2000, 20000}})->Unit(benchmark::kMillisecond);

void BM_Transform(benchmark::State& state) {
    const FeatureExtractor extractor = Fitted(2000);
    FeatureWorkspace workspace;
    const Eigen::VectorXd raw = extractor.RawFeatures(CarCluster(1000, 4), &workspace);
    Eigen::VectorXd out(extractor.OutputSize());
    for (auto _ : state) {
        extractor.Transform(raw, out);
        benchmark::DoNotOptimize(out.data());
    }
}
BENCHMARK(BM_Transform)->Unit(benchmark::kMicrosecond);

// Visible faces (rear or front, and one side) of a yaw-rotated box at `distance`, on scan rings
// whose spacing grows with distance.
Points ScannedObject(int n, const Eigen::Vector3f& size, float yaw, float distance, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::normal_distribution<float> noise(0.0f, 0.01f);
    const float ring = 0.006f * distance;
    const Eigen::Matrix3f rotation =
        Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix();
    Points points(3, n);
    for (int i = 0; i < n; ++i) {
        const float z = ring * std::floor(unit(rng) * size.z() / ring);
        const float pick = unit(rng) * (size.x() + size.y());
        Eigen::Vector3f q = pick < size.y() ? Eigen::Vector3f(0.0f, pick, z)
                                            : Eigen::Vector3f(pick - size.y(), 0.0f, z);
        q -= Eigen::Vector3f(size.x() / 2, size.y() / 2, 0.0f);
        points.col(i) = rotation * q + Eigen::Vector3f(distance, 0.0f, -1.6f) +
                        Eigen::Vector3f(noise(rng), noise(rng), noise(rng));
    }
    return points;
}

void BM_PcaScoreNoise(benchmark::State& state) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<Points> train;
    std::vector<Points> test;
    for (int i = 0; i < 240; ++i) {
        const int kind = i % 3;
        const Eigen::Vector3f size =
            kind == 0
                ? Eigen::Vector3f(4.2f + 0.6f * u(rng), 1.7f + 0.2f * u(rng), 1.4f + 0.3f * u(rng))
            : kind == 1
                ? Eigen::Vector3f(0.5f + 0.3f * u(rng), 0.5f + 0.2f * u(rng), 1.6f + 0.3f * u(rng))
                : Eigen::Vector3f(1.7f + 0.2f * u(rng), 0.5f + 0.2f * u(rng), 1.6f + 0.2f * u(rng));
        const float distance = 8.0f + 30.0f * u(rng);
        const int n =
            std::clamp(int(18000.0f * size.x() * size.z() / (distance * distance)), 30, 3000);
        (i < 200 ? train : test).push_back(ScannedObject(n, size, 6.28f * u(rng), distance, rng()));
    }
    double fraction = 0.0;
    for (auto _ : state) {
        FeatureConfig config;
        config.blocks = {"esf", "statistics"};  // the PCA scores' noise comes from the ESF alone
        config.esf.samples = int(state.range(0));
        FeatureExtractor extractor(config);
        FeatureWorkspace workspace;
        Eigen::MatrixXd raw(Eigen::Index(train.size()), extractor.RawSize());
        for (size_t i = 0; i < train.size(); ++i) {
            raw.row(Eigen::Index(i)) = extractor.RawFeatures(train[i], &workspace);
        }
        extractor.Fit(raw);
        const int k = config.pca_components;
        Eigen::VectorXd noise = Eigen::VectorXd::Zero(k);
        constexpr int kSeeds = 8;
        for (const Points& object : test) {
            Eigen::MatrixXd scores(kSeeds, k);
            for (int seed = 0; seed < kSeeds; ++seed) {
                FeatureConfig reseeded = config;
                reseeded.esf.seed = uint64_t(100 + seed);
                const FeatureExtractor other = FeatureExtractor::FromParameters(
                    reseeded, {extractor.block(0).Save(), extractor.block(1).Save()});
                Eigen::VectorXd out(other.OutputSize());
                other.Transform(other.RawFeatures(object, &workspace), out);
                scores.row(seed) = out.head(k).transpose();
            }
            const Eigen::MatrixXd centred = scores.rowwise() - scores.colwise().mean();
            noise += (centred.array().square().colwise().sum() / (kSeeds - 1)).matrix().transpose();
        }
        noise /= double(test.size());
        fraction = noise.sum() / extractor.block(0).Save().Vector("explained_variance").sum();
    }
    state.counters["noise_fraction"] = fraction;
}
BENCHMARK(BM_PcaScoreNoise)
    ->Arg(500)
    ->Arg(1000)
    ->Arg(2000)
    ->Arg(5000)
    ->Arg(20000)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

void BM_Fit(benchmark::State& state) {
    FeatureConfig config;
    config.esf.samples = 2000;
    FeatureExtractor extractor(config);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    // Random raw rows: the fit's cost depends on the sizes only.
    Eigen::MatrixXd raw(state.range(0), extractor.RawSize());
    for (Eigen::Index i = 0; i < raw.size(); ++i) raw.data()[i] = unit(rng);
    for (auto _ : state) {
        extractor.Fit(raw);
        benchmark::DoNotOptimize(&extractor);
    }
}
BENCHMARK(BM_Fit)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace frustum3d

BENCHMARK_MAIN();
