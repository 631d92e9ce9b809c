#pragma once
// Options and helpers shared by the frustum3d commands.

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/detectors2d/proposal_sources.hpp"
#include "frustum3d/proposals/proposal.hpp"
#include "frustum3d/workflows/run.hpp"
#include "frustum3d/workflows/workflows.hpp"

namespace frustum3d::cli {

/// --dataset, --dataroot, --version, --split, --scenes and the annotation filters.
struct DatasetArgs {
    std::string dataset;
    std::string dataroot;
    std::string version = "v1.0-mini";
    std::string split;
    std::vector<std::string> scenes;
    std::string time_part;
    std::vector<std::string> classes;
    int min_visibility = 0;
    int min_lidar_points = 0;
    double max_distance = 0.0;   // 0 = no limit
    PastScanOptions past_scans;  // not an option of every command: detect's --past-scans

    /// Adds the options; `with_filters` false leaves out the annotation filters (for commands
    /// that need every annotation, such as evaluate).
    void Register(CLI::App* command, bool with_filters = true);
    DatasetOptions ToOptions() const;
    std::unique_ptr<Dataset> Open() const;
};

/// --min-depth, --near-plane, --all-cameras.
struct ProposalArgs {
    GtProposalConfig config;
    void Register(CLI::App* command);
};

/// --proposals gt|file|dnn and the options of the file and dnn sources.
struct ProposalSourceArgs {
    std::string source = "gt";
    std::string detections;
    std::string detections_format = "auto";
    std::vector<std::string> detector_files;
    std::string class_map;
    double min_score = 0.0;
    Detector2DConfig dnn;

    void Register(CLI::App* command, const std::string& purpose);
    /// The source's options; `gt` carries the ground-truth proposal settings. Detector proposals
    /// are matched to the ground truth (2D IoU >= 0.5) and never cropped (the detector crops).
    ProposalSourceOptions ToOptions(const GtProposalConfig& gt) const;
};

/// A one-line progress bar on stderr, drawn only when stderr is a terminal.
class ProgressBar {
  public:
    explicit ProgressBar(std::string label);
    ~ProgressBar();
    void Update(size_t done, size_t total);

  private:
    std::string label_;
    bool enabled_;
    int last_permille_ = -1;
};

/// `evaluate`: scores a results file (nuScenes submission or KITTI label folder; `format` empty
/// = the dataset's) against `data`'s ground truth, prints the official table and writes the
/// summary (`out`) and curves (`details`), saying so unless `announce` is false. Returns the table.
std::string EvaluateResults(const DatasetArgs& data, const std::string& results,
                            const std::string& format, const std::string& out,
                            const std::string& details, bool announce = true);

/// Refuses "nan" and "inf", which CLI11's Range and NonNegativeNumber let through (a NaN fails
/// both of Range's comparisons).
const CLI::Validator& FiniteNumber();

void RegisterInfo(CLI::App* app);
void RegisterFixture(CLI::App* app);
void RegisterSynth(CLI::App* app);
void RegisterPipeline(CLI::App* app);
void RegisterDetect(CLI::App* app);
void RegisterReport(CLI::App* app);
void RegisterView(CLI::App* app);
void RegisterEvaluate(CLI::App* app);

}  // namespace frustum3d::cli
