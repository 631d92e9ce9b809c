#include "frustum3d/core/features/features.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "frustum3d/core/base/text.hpp"

namespace frustum3d {

std::vector<std::string> FeatureBlocksOf(const std::string& spec) {
    if (spec == "paper") return {"esf", "statistics"};
    const std::vector<std::string> blocks = SplitList(spec);
    const std::vector<std::string> known = FeatureBlockNames();
    for (size_t i = 0; i < blocks.size(); ++i) {
        if (std::find(known.begin(), known.end(), blocks[i]) == known.end()) {
            MakeFeatureBlock(blocks[i], FeatureConfig{});  // throws, naming the known blocks
        }
        if (std::count(blocks.begin(), blocks.end(), blocks[i]) > 1) {
            throw std::invalid_argument("features: block '" + blocks[i] + "' given twice");
        }
    }
    if (blocks.empty()) throw std::invalid_argument("features: no feature block in '" + spec + "'");
    return blocks;
}

FeatureExtractor::FeatureExtractor(const FeatureConfig& config) : config_(config) {
    if (config_.blocks.empty()) throw std::invalid_argument("features: no feature block");
    for (const std::string& name : config_.blocks) {
        for (const auto& block : blocks_) {
            if (block->Name() == name) {
                throw std::invalid_argument("features: block '" + name + "' given twice");
            }
        }
        blocks_.push_back(MakeFeatureBlock(name, config_));
        raw_offsets_.push_back(raw_offsets_.back() + blocks_.back()->RawSize());
        output_offsets_.push_back(output_offsets_.back() + blocks_.back()->OutputSize());
    }
}

FeatureExtractor::FeatureExtractor(const FeatureExtractor& other)
    : config_(other.config_),
      raw_offsets_(other.raw_offsets_),
      output_offsets_(other.output_offsets_) {
    for (const auto& block : other.blocks_) blocks_.push_back(block->Clone());
}

FeatureExtractor& FeatureExtractor::operator=(const FeatureExtractor& other) {
    if (this != &other) *this = FeatureExtractor(other);
    return *this;
}

FeatureExtractor FeatureExtractor::FromParameters(const FeatureConfig& config,
                                                  const std::vector<Parameters>& blocks) {
    FeatureExtractor extractor(config);
    if (int(blocks.size()) != extractor.NumBlocks()) {
        throw std::invalid_argument("features: " + std::to_string(blocks.size()) +
                                    " saved blocks for " + std::to_string(extractor.NumBlocks()) +
                                    " configured");
    }
    for (size_t i = 0; i < blocks.size(); ++i) extractor.blocks_[i]->Load(blocks[i]);
    return extractor;
}

void FeatureExtractor::RawFeatures(const Points& cluster, FeatureWorkspace* workspace,
                                   Eigen::Ref<Eigen::VectorXd> raw,
                                   const FeatureContext& context) const {
    if (workspace == nullptr) throw std::invalid_argument("features: null workspace");
    if (raw.size() != RawSize()) {
        throw std::invalid_argument("features: raw vector has " + std::to_string(raw.size()) +
                                    " values, expected " + std::to_string(RawSize()));
    }
    if (workspace->names != config_.blocks) {  // first use, or another extractor's
        workspace->blocks.clear();
        for (const auto& block : blocks_) workspace->blocks.push_back(block->MakeScratch());
        workspace->names = config_.blocks;
    }
    for (size_t i = 0; i < blocks_.size(); ++i) {
        blocks_[i]->Compute(cluster, context, workspace->blocks[i].get(),
                            raw.segment(raw_offsets_[i], blocks_[i]->RawSize()));
    }
}

Eigen::VectorXd FeatureExtractor::RawFeatures(const Points& cluster, FeatureWorkspace* workspace,
                                              const FeatureContext& context) const {
    Eigen::VectorXd raw(RawSize());
    RawFeatures(cluster, workspace, raw, context);
    return raw;
}

void FeatureExtractor::Fit(const Eigen::MatrixXd& raw) {
    if (raw.cols() != RawSize()) {
        throw std::invalid_argument("features: training matrix has " + std::to_string(raw.cols()) +
                                    " columns, expected " + std::to_string(RawSize()));
    }
    if (raw.rows() == 0) throw std::invalid_argument("features: no training objects");
    if (!raw.allFinite()) throw std::invalid_argument("features: non-finite training value");
    // Fit copies first so that a failure leaves the extractor as it was.
    std::vector<std::unique_ptr<FeatureBlock>> fitted;
    for (size_t i = 0; i < blocks_.size(); ++i) {
        fitted.push_back(blocks_[i]->Clone());
        fitted.back()->Fit(raw.middleCols(raw_offsets_[i], blocks_[i]->RawSize()));
    }
    blocks_ = std::move(fitted);
}

bool FeatureExtractor::fitted() const {
    return std::all_of(blocks_.begin(), blocks_.end(), [](const auto& b) { return b->fitted(); });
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
    for (size_t i = 0; i < blocks_.size(); ++i) {
        out.middleCols(output_offsets_[i], blocks_[i]->OutputSize()) =
            blocks_[i]->Transform(raw.middleCols(raw_offsets_[i], blocks_[i]->RawSize()));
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
    for (size_t i = 0; i < blocks_.size(); ++i) {
        blocks_[i]->Transform(raw.segment(raw_offsets_[i], blocks_[i]->RawSize()),
                              out.segment(output_offsets_[i], blocks_[i]->OutputSize()));
    }
}

}  // namespace frustum3d
