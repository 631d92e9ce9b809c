// frustum3d detect: a trained model on every frame of a dataset, written in the dataset's
// official results format.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common.hpp"
#include "frustum3d/core/text.hpp"
#include "frustum3d/detectors2d/proposal_sources.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/viz/report.hpp"
#include "frustum3d/workflows/detect.hpp"
#include "frustum3d/workflows/results.hpp"

namespace frustum3d::cli {
void RegisterDetect(CLI::App* app) {
    auto* command = app->add_subcommand(
        "detect",
        "Detect 3D boxes on every frame of a dataset from 2D proposals (ground truth, a detection "
        "file or a built-in 2D detector) and write them as official results");
    auto data = std::make_shared<DatasetArgs>();
    auto proposals = std::make_shared<ProposalArgs>();
    auto model = std::make_shared<std::string>();
    auto sources = std::make_shared<ProposalSourceArgs>();
    auto format = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto report = std::make_shared<std::string>();
    auto threads = std::make_shared<int>(0);
    auto no_merge = std::make_shared<bool>(false);
    data->Register(command);
    proposals->Register(command);
    command->add_option("--model", *model, "Model file from train")->required();
    sources->Register(command, "");
    command
        ->add_option("--format", *format,
                     "Results format: nuscenes (one submission JSON) or kitti (a folder of label "
                     "files); default: the dataset's")
        ->check(CLI::IsMember({"nuscenes", "kitti"}));
    command->add_option("--out", *out, "Results file (nuscenes) or folder (kitti)")->required();
    command->add_option("--report", *report,
                        "Also evaluate the results officially and write an HTML report with "
                        "pictures of the frames to this folder");
    command->add_option("--threads", *threads, "Frames in parallel (0 = all cores)")
        ->check(CLI::NonNegativeNumber);
    command->add_flag("--no-merge", *no_merge,
                      "Keep every proposal's box (default: one box per object where several "
                      "cameras saw it)");
    command->callback([=] {
        TrainingRecord record;
        const Detector detector = LoadModel(*model, &record);
        DatasetArgs args = *data;
        if (args.classes.empty()) args.classes = SplitList(record.classes);
        const std::string results_format = format->empty() ? args.dataset : *format;
        if (results_format != args.dataset) {
            throw std::invalid_argument("--format " + results_format + " needs a " +
                                        results_format + " dataset");
        }
        const auto dataset = args.Open();

        const ProposalSourceOptions options = sources->ToOptions(proposals->config);
        const std::unique_ptr<ProposalSource> proposal_source = MakeProposalSource(options);
        proposal_source->CheckDataset(*dataset);
        const ProposalFunction propose = ProposalsOfClasses(*proposal_source, args.classes);
        DetectRunConfig config;
        config.threads = *threads;
        config.duplicates.enabled = !*no_merge;
        ProgressBar bar("detecting");
        const DetectRunResult run =
            DetectDataset(*dataset, detector, propose, config,
                          [&bar](size_t done, size_t total) { bar.Update(done, total); });
        if (results_format == "kitti") {
            WriteKittiResults(dynamic_cast<const KittiDataset&>(*dataset), run, *out);
        } else {
            WriteNuScenesResults(run, *out);
        }
        std::printf("%s; wrote %s\n", DescribeDetectRun(run, sources->source).c_str(),
                    out->c_str());
        const std::string source_times = proposal_source->TimesSummary();
        if (!source_times.empty()) std::printf("%s\n", source_times.c_str());
        if (!report->empty()) {
            ReportInputs inputs;
            DatasetArgs unfiltered = args;  // the official evaluation needs every annotation
            unfiltered.classes.clear();
            unfiltered.min_visibility = unfiltered.min_lidar_points = 0;
            unfiltered.max_distance = 0.0;
            if (results_format == "nuscenes") {
                inputs.nuscenes_summary_json = *report + "/nuscenes_summary.json";
                inputs.nuscenes_details_json = *report + "/nuscenes_details.json";
            }
            const std::string summary = results_format == "nuscenes"
                                            ? inputs.nuscenes_summary_json
                                            : *report + "/kitti_summary.json";
            inputs.evaluation_text = EvaluateResults(unfiltered, *out, results_format, summary,
                                                     inputs.nuscenes_details_json);
            if (results_format == "nuscenes") inputs.evaluation_text.clear();  // tables instead
            inputs.gallery_dir = *report + "/frames.gallery";
            RenderDetectionGallery(*dataset, detector, run, inputs.gallery_dir);
            WriteReport(inputs, *report);
            std::printf("wrote the report %s/index.html\n", report->c_str());
        }
    });
}

}  // namespace frustum3d::cli
