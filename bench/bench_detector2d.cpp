// The 2D detector (yolo-fastest-1.1 on OpenCV DNN, CPU): time per KITTI image at the model's own
// 320 x 320 input and at 640 x 192 (KITTI's aspect), and per six-camera nuScenes keyframe as one
// batch and one by one, with 1 and 2 OpenCV threads. Preprocessing, the forward pass, decoding and
// NMS are timed; image decoding is not. Needs ../shared (models/yolo-fastest-1.1 and the data);
// without it every benchmark reports an error.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "frustum3d/detectors2d/yolo.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

fs::path Shared() { return FRUSTUM3D_SHARED_DIR; }

Detector2DConfig Model(int threads) {
    const fs::path dir = Shared() / "models" / "yolo-fastest-1.1";
    Detector2DConfig config;
    config.darknet_cfg = (dir / "yolo-fastest-1.1.cfg").string();
    config.darknet_weights = (dir / "yolo-fastest-1.1.weights").string();
    config.threads = threads;
    return config;
}

std::vector<cv::Mat> NuScenesImages() {
    std::vector<cv::Mat> images;
    const fs::path samples = Shared() / "data" / "nuscenes-sample" / "samples";
    for (const char* channel : {"CAM_FRONT", "CAM_FRONT_RIGHT", "CAM_BACK_RIGHT", "CAM_BACK",
                                "CAM_BACK_LEFT", "CAM_FRONT_LEFT"}) {
        std::error_code ec;
        if (!fs::is_directory(samples / channel, ec)) return {};
        for (const auto& entry : fs::directory_iterator(samples / channel)) {
            images.push_back(cv::imread(entry.path().string()));
            break;
        }
    }
    return images;
}

void Run(benchmark::State& state, Detector2DConfig config, const std::vector<cv::Mat>& images) {
    for (const cv::Mat& image : images) {
        if (image.empty()) {
            state.SkipWithError("../shared data or model missing");
            return;
        }
    }
    if (images.empty() || !fs::exists(config.darknet_cfg)) {
        state.SkipWithError("../shared data or model missing");
        return;
    }
    YoloDetector detector(std::move(config));
    detector.Detect(images);  // warm-up (allocations, batch check)
    size_t detections = 0;
    for (auto _ : state) {
        const auto result = detector.Detect(images);
        detections = 0;
        for (const auto& per_image : result) detections += per_image.size();
        benchmark::DoNotOptimize(detections);
    }
    state.counters["images"] = double(images.size());
    state.counters["detections"] = double(detections);
    // Wall time per image (printed in seconds with an SI prefix, e.g. "24ms").
    state.counters["per_image"] =
        benchmark::Counter(double(images.size()), benchmark::Counter::kIsIterationInvariantRate |
                                                      benchmark::Counter::kInvert);
    state.counters["batch"] = detector.Batching() && images.size() > 1 ? 1.0 : 0.0;
    cv::setNumThreads(-1);
}

void BM_KittiImage(benchmark::State& state) {
    const cv::Mat image =
        cv::imread((Shared() / "data/kitti/training/image_2/000021.png").string());
    Detector2DConfig config = Model(int(state.range(0)));
    if (state.range(1) != 0) {
        config.input_width = 640;
        config.fit_aspect = true;
        config.resize = YoloResize::kLetterbox;
    }
    Run(state, config, {image});
}
BENCHMARK(BM_KittiImage)
    ->ArgNames({"threads", "wide"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_NuScenesSixCameras(benchmark::State& state) {
    Detector2DConfig config = Model(int(state.range(0)));
    config.batch = state.range(1) != 0;
    Run(state, config, NuScenesImages());
}
BENCHMARK(BM_NuScenesSixCameras)
    ->ArgNames({"threads", "batch"})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Args({2, 1})
    ->Args({2, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace frustum3d

BENCHMARK_MAIN();
