#include "frustum3d/core/features.hpp"

#include <stdexcept>
#include <string>

namespace frustum3d {

FeatureExtractor::FeatureExtractor(const FeatureConfig& config) : config_(config) {
    ValidateEsfConfig(config_.esf);
    if (UsesEsf() && config_.pca_components < 1) {
        throw std::invalid_argument("features: pca_components must be >= 1, got " +
                                    std::to_string(config_.pca_components));
    }
}

FeatureExtractor FeatureExtractor::FromParameters(const FeatureConfig& config,
                                                  MinMaxScaler esf_scaler, Pca esf_pca,
                                                  StandardScaler statistics_scaler) {
    FeatureExtractor extractor(config);
    if (extractor.UsesEsf()) {
        if (esf_scaler.features() != extractor.EsfRawSize() ||
            esf_pca.features() != extractor.EsfRawSize() ||
            esf_pca.components_count() != config.pca_components) {
            throw std::invalid_argument(
                "features: the ESF scaler and PCA do not match the configuration");
        }
    }
    if (extractor.UsesStatistics() && statistics_scaler.features() != kStatisticsSize) {
        throw std::invalid_argument("features: the statistics scaler does not have 22 features");
    }
    extractor.esf_scaler_ = std::move(esf_scaler);
    extractor.esf_pca_ = std::move(esf_pca);
    extractor.statistics_scaler_ = std::move(statistics_scaler);
    return extractor;
}

int FeatureExtractor::OutputSize() const {
    return (UsesEsf() ? config_.pca_components : 0) + (UsesStatistics() ? kStatisticsSize : 0);
}

void FeatureExtractor::RawFeatures(const Points& cluster, FeatureWorkspace* workspace,
                                   Eigen::Ref<Eigen::VectorXd> raw) const {
    if (workspace == nullptr) throw std::invalid_argument("features: null workspace");
    if (raw.size() != RawSize()) {
        throw std::invalid_argument("features: raw vector has " + std::to_string(raw.size()) +
                                    " values, expected " + std::to_string(RawSize()));
    }
    raw.setZero();
    if (UsesEsf()) {
        Eigen::VectorXf& esf = workspace->esf_values;
        if (esf.size() != EsfRawSize()) esf.resize(EsfRawSize());
        ComputeEsf(cluster, config_.esf, &workspace->esf, esf);
        raw.head(EsfRawSize()) = esf.cast<double>();
    }
    if (UsesStatistics()) {
        ComputeStatistics(cluster, &workspace->statistics, raw.tail(kStatisticsSize));
    }
}

Eigen::VectorXd FeatureExtractor::RawFeatures(const Points& cluster,
                                              FeatureWorkspace* workspace) const {
    Eigen::VectorXd raw(RawSize());
    RawFeatures(cluster, workspace, raw);
    return raw;
}

void FeatureExtractor::Fit(const Eigen::MatrixXd& raw) {
    if (raw.cols() != RawSize()) {
        throw std::invalid_argument("features: training matrix has " + std::to_string(raw.cols()) +
                                    " columns, expected " + std::to_string(RawSize()));
    }
    if (raw.rows() == 0) throw std::invalid_argument("features: no training objects");
    if (!raw.allFinite()) throw std::invalid_argument("features: non-finite training value");
    // Fit into locals first so that a failure leaves the extractor as it was.
    MinMaxScaler esf_scaler;
    Pca esf_pca;
    StandardScaler statistics_scaler;
    if (UsesEsf()) {
        const Eigen::MatrixXd esf = raw.leftCols(EsfRawSize());
        esf_scaler.Fit(esf);
        esf_pca.Fit(esf_scaler.Transform(esf), config_.pca_components);
    }
    if (UsesStatistics()) statistics_scaler.Fit(raw.rightCols(kStatisticsSize));
    esf_scaler_ = std::move(esf_scaler);
    esf_pca_ = std::move(esf_pca);
    statistics_scaler_ = std::move(statistics_scaler);
}

bool FeatureExtractor::fitted() const {
    return (!UsesEsf() || (esf_scaler_.fitted() && esf_pca_.fitted())) &&
           (!UsesStatistics() || statistics_scaler_.fitted());
}

void FeatureExtractor::CheckFitted() const {
    if (!fitted()) throw std::logic_error("features: Transform before Fit");
}

Eigen::MatrixXd FeatureExtractor::Transform(const Eigen::MatrixXd& raw) const {
    CheckFitted();
    if (raw.cols() != RawSize()) {
        throw std::invalid_argument("features: matrix has " + std::to_string(raw.cols()) +
                                    " columns, expected " + std::to_string(RawSize()));
    }
    Eigen::MatrixXd out(raw.rows(), OutputSize());
    Eigen::Index column = 0;
    if (UsesEsf()) {
        const int k = config_.pca_components;
        out.middleCols(column, k) =
            esf_pca_.Transform(esf_scaler_.Transform(raw.leftCols(EsfRawSize())));
        column += k;
    }
    if (UsesStatistics()) {
        out.middleCols(column, kStatisticsSize) =
            statistics_scaler_.Transform(raw.rightCols(kStatisticsSize));
    }
    return out;
}

void FeatureExtractor::Transform(const SampleIn& raw, SampleOut out) const {
    CheckFitted();
    if (raw.size() != RawSize() || out.size() != OutputSize()) {
        throw std::invalid_argument("features: sample has " + std::to_string(raw.size()) +
                                    " raw / " + std::to_string(out.size()) +
                                    " output values, expected " + std::to_string(RawSize()) +
                                    " / " + std::to_string(OutputSize()));
    }
    Eigen::Index column = 0;
    if (UsesEsf()) {
        // MinMax and PCA fused column by column: the same arithmetic as chaining the two
        // single-sample transforms, without a 640-value temporary.
        const int k = config_.pca_components;
        auto scores = out.segment(0, k);
        scores.setZero();
        const Eigen::VectorXd& lo = esf_scaler_.data_min();
        const Eigen::VectorXd& scale = esf_scaler_.scale();
        const Eigen::VectorXd& mean = esf_pca_.mean();
        const Eigen::MatrixXd& components = esf_pca_.components();
        for (Eigen::Index j = 0; j < EsfRawSize(); ++j) {
            const double scaled = (raw[j] - lo[j]) * scale[j];
            scores += components.col(j) * (scaled - mean[j]);
        }
        column += k;
    }
    if (UsesStatistics()) {
        statistics_scaler_.Transform(raw.segment(StatisticsOffset(), kStatisticsSize),
                                     out.segment(column, kStatisticsSize));
    }
}

}  // namespace frustum3d
