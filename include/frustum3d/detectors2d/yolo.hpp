#pragma once
// A YOLO-family 2D detector on OpenCV DNN: Darknet (cfg + weights) and ONNX models (YOLOv5- and
// YOLOv8-style outputs). Preprocessing (letterbox or stretch), decoding, class-wise NMS and the
// mapping of boxes back to the full image are separate functions so they can be tested on
// hand-built network outputs.

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "frustum3d/proposals/proposal_source.hpp"

namespace frustum3d {

/// How the rows of a YOLO output are laid out.
enum class YoloLayout {
    kAuto,     ///< Darknet for a Darknet model; for ONNX from the output shape (see DecodeYolo)
    kDarknet,  ///< OpenCV's Darknet [yolo] layers: rows [cx, cy, w, h, objectness, C class
               ///< scores], coordinates normalised to the input size, class scores already
               ///< multiplied by the objectness (OpenCV's region layer does this)
    kYoloV5,   ///< rows [cx, cy, w, h, objectness, C class probabilities] in input pixels;
               ///< score = objectness x class probability
    kYoloV8,   ///< columns [cx, cy, w, h, C class scores] in input pixels ([4 + C, N], transposed
               ///< against v5, no objectness); score = class score
};

/// How an image is fitted to the network input.
enum class YoloResize {
    kAuto,       ///< as the model was trained: Darknet's [net] letterbox option (stretch when
                 ///< absent, Darknet's default); letterbox for ONNX (YOLOv5/v8 practice)
    kLetterbox,  ///< keep the aspect ratio, centre, pad with gray 114
    kStretch,    ///< resize to the input size, aspect ratio not kept
};

/// The map from image pixels to network-input pixels: input = image * scale + pad.
struct InputTransform {
    double scale_x = 1.0;  ///< input px per image px, horizontally
    double scale_y = 1.0;  ///< input px per image px, vertically
    double pad_x = 0.0;    ///< left padding [input px]
    double pad_y = 0.0;    ///< top padding [input px]

    /// A box in input pixels -> image pixels (not clipped).
    Box2D ToImage(const Box2D& input_box) const;
    /// A box in image pixels -> input pixels.
    Box2D ToInput(const Box2D& image_box) const;
};

/// The transform of an image of `image_size` fitted into `input_size` (kLetterbox or kStretch).
/// Letterbox: scale = min(W / w, H / h), the scaled image rounded to whole pixels and centred
/// (the odd pixel of padding goes right / bottom). Throws std::invalid_argument for an empty size
/// or kAuto.
InputTransform ComputeInputTransform(cv::Size image_size, cv::Size input_size, YoloResize resize);

/// The image fitted into the input (same type as `image`), padded with (114, 114, 114).
cv::Mat FitImageToInput(const cv::Mat& image, cv::Size input_size, YoloResize resize,
                        InputTransform* transform);

/// Decodes the output of one image (a 2D float matrix: [N, 5 + C] rows for Darknet and v5,
/// [4 + C, N] for v8; or a 3D [1, ., .] blob) into detections in input pixels, before NMS: per
/// candidate the best class, kept when its score is at least `confidence_threshold`.
/// kAuto decides from the shape: [4 + C, N] with N > 4 + C is v8, [N, 5 + C] is v5. Throws
/// std::invalid_argument for a shape that does not fit the layout and the number of classes.
std::vector<Detection2D> DecodeYolo(const cv::Mat& output, YoloLayout layout,
                                    const std::vector<std::string>& class_names,
                                    double confidence_threshold, cv::Size input_size);

/// The 2D output of image `index` of a batch of `batch` images ([B, ., .] blobs, or 2D Darknet
/// outputs stacked by image). Throws std::invalid_argument when the shape does not split.
cv::Mat OutputOfImage(const cv::Mat& output, int index, int batch);

/// Detections of one image from its raw outputs: decoded, mapped to image pixels through
/// `transform`, clipped to the image, class-wise NMS, at most `max_detections` by score.
std::vector<Detection2D> PostprocessYolo(const std::vector<cv::Mat>& outputs, YoloLayout layout,
                                         const std::vector<std::string>& class_names,
                                         double confidence_threshold, double nms_iou,
                                         cv::Size input_size, const InputTransform& transform,
                                         cv::Size image_size, int max_detections);

/// The largest network input a Darknet cfg may ask for [px per side]: the input blob takes 12
/// bytes a pixel (3 float channels), 200 MiB at this size; real models use 320..1280.
inline constexpr int kMaxDarknetInputSize = 4096;

/// What the detector takes from the [net] (or [network]) section of a Darknet cfg; 0 / false when
/// not given.
struct DarknetNet {
    int width = 0;           ///< network input [px]
    int height = 0;          ///< network input [px]
    bool letterbox = false;  ///< Darknet's default
};

/// The [net] section of a Darknet cfg's text (`path` names the file in messages). Throws
/// DatasetError for a width or height that is not an integer in 1..kMaxDarknetInputSize or a
/// letterbox that is not an integer. Other sections are left to OpenCV.
DarknetNet ParseDarknetNet(const std::string& text, const std::string& path);

struct Detector2DConfig {
    std::string darknet_cfg;      ///< Darknet .cfg (with darknet_weights) ...
    std::string darknet_weights;  ///< ... Darknet .weights
    std::string onnx;             ///< or an ONNX model
    std::string class_names;      ///< file with one class name per line; empty: the COCO-80 names
    int input_width = 0;      ///< network input [px], a multiple of 32; 0: Darknet cfg, else 640
    int input_height = 0;     ///< network input [px], a multiple of 32; 0: Darknet cfg, else 640
    bool fit_aspect = false;  ///< true: input height = input width x the image's aspect ratio,
                              ///< rounded to 32 (fully convolutional models such as Darknet's;
                              ///< the first image of a batch decides)
    YoloResize resize = YoloResize::kAuto;  ///< how images are fitted to the input
    YoloLayout layout = YoloLayout::kAuto;  ///< output layout
    double confidence_threshold = 0.25;     ///< minimum detection score [0, 1] (OpenCV's Darknet
                                            ///< [yolo] layers already zero scores <= 0.2)
    double nms_iou = 0.45;                  ///< class-wise NMS IoU threshold [0, 1]
    int max_detections = 300;               ///< per image, highest scores first
    int threads = 1;  ///< OpenCV threads (cv::setNumThreads, process-wide); 0 leaves OpenCV's
    /// Decode JPEG images at 1/2, 1/4 or 1/8 of their size (libjpeg's DCT scaling, far cheaper
    /// than a full decode) when the reduced image is still at least the network input; boxes are
    /// mapped back to full-resolution pixels (DecodeReduction).
    bool reduced_decode = true;
    bool batch = true;  ///< run the images of one call as one batch where the model allows
};

/// Where a 2D detector's time goes, summed over the calls [s].
struct Detector2DTimes {
    double decode = 0.0;       ///< reading and decoding the images
    double preprocess = 0.0;   ///< fitting them to the input and building the blob
    double network = 0.0;      ///< the forward pass
    double postprocess = 0.0;  ///< decoding the outputs, NMS, mapping boxes to the image
    int frames = 0;            ///< calls (frames)
    int images = 0;            ///< images in them
};

/// The factor (1, 2, 4 or 8) by which an image of `image_size` can be decoded smaller and still
/// be at least the network input of `config` in both directions (1 when config.reduced_decode is
/// off).
int DecodeReduction(cv::Size image_size, const Detector2DConfig& config);

/// A YOLO detector. Not thread-safe (one forward pass at a time).
class YoloDetector {
  public:
    /// Loads the model. Throws DatasetError naming the file for a missing or unreadable model or
    /// class names file, std::invalid_argument for a bad configuration.
    explicit YoloDetector(Detector2DConfig config);
    ~YoloDetector();
    YoloDetector(YoloDetector&&) noexcept;
    YoloDetector& operator=(YoloDetector&&) noexcept;

    /// Detections of each image (BGR, 8-bit, as cv::imread gives them), in image pixels.
    std::vector<std::vector<Detection2D>> Detect(const std::vector<cv::Mat>& images);

    const std::vector<std::string>& ClassNames() const;
    /// The configuration with the model's input size, resize and layout resolved.
    const Detector2DConfig& config() const;
    /// False once the model refused a batch (then images run one by one).
    bool Batching() const;
    /// Preprocessing, network and postprocessing times of every Detect call so far.
    const Detector2DTimes& Times() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Proposals from a YOLO detector run on the frame's camera images (all cameras of a frame in one
/// batch). Thread-safe: calls are serialised.
class DnnProposalSource : public ProposalSource {
  public:
    DnnProposalSource(Detector2DConfig detector, ClassMap classes,
                      DetectionProposalConfig config = {});
    ~DnnProposalSource() override;
    std::string Name() const override { return "dnn"; }
    /// Throws DatasetError naming the image for a missing or undecodable image, or one whose size
    /// differs from the camera's calibration.
    std::vector<Proposal> Propose(const Frame& frame) const override;
    /// The raw detections of each camera of a frame (before class mapping), in full-resolution
    /// pixels (images are decoded at DecodeReduction of their size).
    std::vector<std::vector<Detection2D>> DetectFrame(const Frame& frame) const;
    /// Where the time went, over every frame so far.
    Detector2DTimes Times() const;
    std::string TimesSummary() const override;

  private:
    struct State;
    std::unique_ptr<State> state_;
    ClassMap classes_;
    DetectionProposalConfig config_;
};

}  // namespace frustum3d
