// The YOLO detector on OpenCV DNN and the proposal source built on it.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>

#include "frustum3d/core/base/text.hpp"
#include "frustum3d/core/base/timer.hpp"
#include "frustum3d/detectors2d/yolo.hpp"
#include "frustum3d/io/errors.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

void RequireFile(const std::string& path, const char* what) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw DatasetError(path, std::string(what) + " is missing");
}

std::vector<std::string> ReadClassNames(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw DatasetError(path, "class names file is missing or cannot be opened");
    std::vector<std::string> names;
    std::string line;
    while (std::getline(in, line)) {
        line = std::string(Trim(line));
        if (!line.empty()) names.push_back(line);
    }
    if (names.empty()) throw DatasetError(path, "class names file has no names");
    return names;
}

// A [net] size: positive and at most kMaxDarknetInputSize (the blob is 12 bytes a pixel).
int NetSize(const std::string& path, const std::string& key, const std::string& value) {
    int size = 0;
    try {
        size = std::stoi(value);
    } catch (const std::exception&) {
        throw DatasetError(path, "[net] " + key + " '" + value + "' is not an integer");
    }
    if (size <= 0 || size > kMaxDarknetInputSize) {
        throw DatasetError(path, "[net] " + key + " " + value + " is not in 1.." +
                                     std::to_string(kMaxDarknetInputSize) + " px");
    }
    return size;
}

}  // namespace

DarknetNet ParseDarknetNet(const std::string& text, const std::string& path) {
    std::istringstream in(text);
    DarknetNet net;
    std::string line;
    bool in_net = false;
    while (std::getline(in, line)) {
        line = std::string(Trim(line.substr(0, line.find_first_of("#;"))));
        if (line.empty()) continue;
        if (line.front() == '[') {
            if (in_net) break;  // the [net] section is over
            in_net = line == "[net]" || line == "[network]";
            continue;
        }
        if (!in_net) continue;
        const size_t equals = line.find('=');
        if (equals == std::string::npos) continue;
        const std::string key(Trim(line.substr(0, equals)));
        const std::string value(Trim(line.substr(equals + 1)));
        if (key == "width") net.width = NetSize(path, key, value);
        if (key == "height") net.height = NetSize(path, key, value);
        if (key == "letterbox") {
            try {
                net.letterbox = std::stoi(value) != 0;
            } catch (const std::exception&) {
                throw DatasetError(path, "[net] letterbox '" + value + "' is not an integer");
            }
        }
    }
    return net;
}

struct YoloDetector::Impl {
    Detector2DConfig config;
    std::vector<std::string> class_names;
    cv::dnn::Net net;
    std::vector<std::string> output_names;
    bool batching = true;
    Detector2DTimes times;

    std::vector<cv::Mat> Forward(const std::vector<cv::Mat>& inputs) {
        Stopwatch watch;
        const cv::Mat blob = cv::dnn::blobFromImages(inputs, 1.0 / 255.0, inputs.front().size(),
                                                     cv::Scalar(), true, false, CV_32F);
        net.setInput(blob);
        times.preprocess += watch.Seconds();
        watch.Restart();
        std::vector<cv::Mat> outputs;
        net.forward(outputs, output_names);
        times.network += watch.Seconds();
        return outputs;
    }
};

int DecodeReduction(cv::Size image_size, const Detector2DConfig& config) {
    if (!config.reduced_decode || config.input_width <= 0) return 1;
    const double width = config.input_width;
    const double height = config.fit_aspect
                              ? width * image_size.height / std::max(1, image_size.width)
                              : double(config.input_height);
    int factor = 1;
    while (factor < 8 && image_size.width / (2.0 * factor) >= width &&
           image_size.height / (2.0 * factor) >= height) {
        factor *= 2;
    }
    return factor;
}

YoloDetector::YoloDetector(Detector2DConfig config) : impl_(std::make_unique<Impl>()) {
    Impl& impl = *impl_;
    const bool darknet = !config.darknet_cfg.empty() || !config.darknet_weights.empty();
    if (darknet == !config.onnx.empty()) {
        throw std::invalid_argument(
            "2D detector: give either a Darknet cfg and weights or an ONNX model");
    }
    if (!(config.confidence_threshold >= 0.0 && config.confidence_threshold <= 1.0) ||
        !(config.nms_iou >= 0.0 && config.nms_iou <= 1.0) || config.max_detections < 1 ||
        config.threads < 0 || config.input_width < 0 || config.input_height < 0) {
        throw std::invalid_argument(
            "2D detector: confidence and NMS thresholds must be in [0, 1], max_detections >= 1, "
            "threads >= 0 and the input size >= 0");
    }
    if (darknet) {
        if (config.darknet_cfg.empty() || config.darknet_weights.empty()) {
            throw std::invalid_argument("2D detector: a Darknet model needs both cfg and weights");
        }
        RequireFile(config.darknet_cfg, "Darknet cfg");
        RequireFile(config.darknet_weights, "Darknet weights");
        std::ifstream cfg(config.darknet_cfg, std::ios::binary);
        std::ostringstream cfg_text;
        cfg_text << cfg.rdbuf();
        if (!cfg) throw DatasetError(config.darknet_cfg, "Darknet cfg cannot be read");
        const DarknetNet net = ParseDarknetNet(cfg_text.str(), config.darknet_cfg);
        if (config.input_width == 0) config.input_width = net.width;
        if (config.input_height == 0) config.input_height = net.height;
        if (config.resize == YoloResize::kAuto) {
            config.resize = net.letterbox ? YoloResize::kLetterbox : YoloResize::kStretch;
        }
        if (config.layout == YoloLayout::kAuto) config.layout = YoloLayout::kDarknet;
        try {
            impl.net = cv::dnn::readNetFromDarknet(config.darknet_cfg, config.darknet_weights);
        } catch (const cv::Exception& error) {
            throw DatasetError(config.darknet_weights,
                               std::string("Darknet model cannot be loaded: ") + error.what());
        }
    } else {
        RequireFile(config.onnx, "ONNX model");
        if (config.resize == YoloResize::kAuto) config.resize = YoloResize::kLetterbox;
        try {
            impl.net = cv::dnn::readNetFromONNX(config.onnx);
        } catch (const cv::Exception& error) {
            throw DatasetError(config.onnx,
                               std::string("ONNX model cannot be loaded: ") + error.what());
        }
    }
    if (config.input_width == 0) config.input_width = 640;
    if (config.input_height == 0) config.input_height = 640;
    if (config.input_width % 32 != 0 || config.input_height % 32 != 0) {
        throw std::invalid_argument(
            "2D detector: input size " + std::to_string(config.input_width) + "x" +
            std::to_string(config.input_height) + " is not a multiple of 32");
    }
    if (impl.net.empty()) {
        throw DatasetError(darknet ? config.darknet_weights : config.onnx, "model is empty");
    }
    impl.class_names =
        config.class_names.empty() ? CocoClassNames() : ReadClassNames(config.class_names);
    impl.net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    impl.net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    impl.output_names = impl.net.getUnconnectedOutLayersNames();
    impl.batching = config.batch;
    if (config.threads > 0) cv::setNumThreads(config.threads);
    impl.config = std::move(config);
}

YoloDetector::~YoloDetector() = default;
YoloDetector::YoloDetector(YoloDetector&&) noexcept = default;
YoloDetector& YoloDetector::operator=(YoloDetector&&) noexcept = default;

const std::vector<std::string>& YoloDetector::ClassNames() const { return impl_->class_names; }
const Detector2DConfig& YoloDetector::config() const { return impl_->config; }
bool YoloDetector::Batching() const { return impl_->batching; }
const Detector2DTimes& YoloDetector::Times() const { return impl_->times; }

std::vector<std::vector<Detection2D>> YoloDetector::Detect(const std::vector<cv::Mat>& images) {
    Impl& impl = *impl_;
    const Detector2DConfig& config = impl.config;
    if (images.empty()) return {};
    ++impl.times.frames;
    impl.times.images += int(images.size());
    Stopwatch watch;
    cv::Size input_size(config.input_width, config.input_height);
    if (config.fit_aspect && !images.front().empty()) {
        const double height =
            double(config.input_width) * images.front().rows / std::max(1, images.front().cols);
        input_size.height = std::max(32, int(std::lround(height / 32.0)) * 32);
    }
    std::vector<cv::Mat> inputs(images.size());
    std::vector<InputTransform> transforms(images.size());
    for (size_t i = 0; i < images.size(); ++i) {
        if (images[i].empty() || images[i].type() != CV_8UC3) {
            throw std::invalid_argument("2D detector: image " + std::to_string(i) +
                                        " is empty or not 8-bit BGR");
        }
        inputs[i] = FitImageToInput(images[i], input_size, config.resize, &transforms[i]);
    }
    impl.times.preprocess += watch.Seconds();
    std::vector<std::vector<Detection2D>> results(images.size());
    auto postprocess = [&](const std::vector<cv::Mat>& outputs, size_t image, int index,
                           int batch) {
        const Stopwatch post;
        std::vector<cv::Mat> own;
        for (const cv::Mat& output : outputs) own.push_back(OutputOfImage(output, index, batch));
        results[image] = PostprocessYolo(
            own, config.layout, impl.class_names, config.confidence_threshold, config.nms_iou,
            input_size, transforms[image], images[image].size(), config.max_detections);
        impl.times.postprocess += post.Seconds();
    };
    if (impl.batching && images.size() > 1) {
        try {
            const std::vector<cv::Mat> outputs = impl.Forward(inputs);
            for (size_t i = 0; i < images.size(); ++i) {
                postprocess(outputs, i, int(i), int(images.size()));
            }
            return results;
        } catch (const cv::Exception&) {
            impl.batching = false;  // a fixed-batch model: run the images one by one from now on
        }
    }
    for (size_t i = 0; i < images.size(); ++i) {
        postprocess(impl.Forward({inputs[i]}), i, 0, 1);
    }
    return results;
}

// ------------------------------------------------------------------------ the proposal source

struct DnnProposalSource::State {
    std::mutex mutex;
    YoloDetector detector;
    double decode_seconds = 0.0;
    explicit State(Detector2DConfig config) : detector(std::move(config)) {}
};

DnnProposalSource::DnnProposalSource(Detector2DConfig detector, ClassMap classes,
                                     DetectionProposalConfig config)
    : state_(std::make_unique<State>(std::move(detector))),
      classes_(std::move(classes)),
      config_(config) {}

DnnProposalSource::~DnnProposalSource() = default;

namespace {

int ReducedReadFlag(int factor) {
    switch (factor) {
        case 2:
            return cv::IMREAD_REDUCED_COLOR_2;
        case 4:
            return cv::IMREAD_REDUCED_COLOR_4;
        case 8:
            return cv::IMREAD_REDUCED_COLOR_8;
        default:
            return cv::IMREAD_COLOR;
    }
}

// An image read at 1/factor of the camera's size: libjpeg rounds its scaled size up, other
// formats are resized (rounding down), so one pixel either way is the reduced size.
bool HasReducedSize(const cv::Mat& image, const PinholeCamera& camera, int factor) {
    return std::abs(image.cols * factor - camera.width) < factor &&
           std::abs(image.rows * factor - camera.height) < factor;
}

}  // namespace

std::vector<std::vector<Detection2D>> DnnProposalSource::DetectFrame(const Frame& frame) const {
    const Stopwatch watch;
    const Detector2DConfig& config = state_->detector.config();
    std::vector<cv::Mat> images;
    std::vector<Eigen::Vector2d> to_full;  // full-resolution px per decoded px (x, y)
    for (const CameraView& view : frame.cameras) {
        std::error_code ec;
        if (!fs::is_regular_file(view.image_path, ec)) {
            throw DatasetError(view.image_path, "image is missing");
        }
        const int factor = DecodeReduction(cv::Size(view.camera.width, view.camera.height), config);
        cv::Mat image = cv::imread(view.image_path, ReducedReadFlag(factor));
        if (image.empty()) throw DatasetError(view.image_path, "image cannot be decoded");
        if (!HasReducedSize(image, view.camera, factor)) {
            const std::string size = std::to_string(image.cols) + "x" + std::to_string(image.rows);
            throw DatasetError(
                view.image_path,
                (factor == 1
                     ? "image is " + size
                     : "image decodes at 1/" + std::to_string(factor) + " of its size as " + size) +
                    " but the calibration says " + std::to_string(view.camera.width) + "x" +
                    std::to_string(view.camera.height));
        }
        to_full.emplace_back(double(view.camera.width) / image.cols,
                             double(view.camera.height) / image.rows);
        images.push_back(std::move(image));
    }
    if (images.empty()) return {};
    const double decode_seconds = watch.Seconds();
    const std::lock_guard<std::mutex> lock(state_->mutex);
    state_->decode_seconds += decode_seconds;
    std::vector<std::vector<Detection2D>> detections = state_->detector.Detect(images);
    for (size_t i = 0; i < detections.size(); ++i) {
        for (Detection2D& d : detections[i]) {
            d.box = {d.box.x1 * to_full[i].x(), d.box.y1 * to_full[i].y(),
                     d.box.x2 * to_full[i].x(), d.box.y2 * to_full[i].y()};
        }
    }
    return detections;
}

Detector2DTimes DnnProposalSource::Times() const {
    const std::lock_guard<std::mutex> lock(state_->mutex);
    Detector2DTimes times = state_->detector.Times();
    times.decode = state_->decode_seconds;
    return times;
}

std::string DnnProposalSource::TimesSummary() const {
    const Detector2DTimes t = Times();
    if (t.frames == 0) return {};
    const double per_frame = 1000.0 / t.frames;
    char line[256];
    std::snprintf(line, sizeof(line),
                  "2D detector per frame (%.1f images): decode %.1f ms, preprocess %.1f, network "
                  "%.1f, postprocess and NMS %.1f",
                  double(t.images) / t.frames, t.decode * per_frame, t.preprocess * per_frame,
                  t.network * per_frame, t.postprocess * per_frame);
    return line;
}

std::vector<Proposal> DnnProposalSource::Propose(const Frame& frame) const {
    return ProposalsFromDetections(frame, DetectFrame(frame), classes_, config_);
}

}  // namespace frustum3d
