#include "frustum3d/detectors2d/proposal_source_options.hpp"

#include <stdexcept>

namespace frustum3d {

std::vector<OptionSpec> ProposalSourceOptionTable(const std::string& purpose) {
    const Detector2DConfig dnn;
    return {
        ChoiceOption("proposals",
                     "2D proposal source " + purpose +
                         ": gt = ground-truth boxes projected into the images; file = "
                         "--detections; dnn = the YOLO model of --detector on the images "
                         "(detector boxes are matched to the ground truth by 2D IoU >= 0.5)",
                     {"gt", "file", "dnn"}, "gt"),
        TextOption("detections",
                   "--proposals file: a folder of KITTI 2D detection files (<frame>.txt) or a "
                   "COCO-style results JSON"),
        ChoiceOption("detections-format", "auto, kitti or coco", {"auto", "kitti", "coco"}, "auto"),
        ListOption("detector",
                   "--proposals dnn: Darknet CFG,WEIGHTS or an ONNX file (YOLO family, COCO "
                   "classes)"),
        IntOption("dnn-input-width",
                  "Network input width [px] (0 = the model's); a multiple of 32"),
        FlagOption("dnn-fit-aspect",
                   "Input height from the image's aspect ratio (fully convolutional models)"),
        NumberOption("dnn-confidence", "2D score threshold",
                     DefaultNumber(dnn.confidence_threshold)),
        IntOption("dnn-threads", "OpenCV threads for the 2D detector", std::to_string(dnn.threads)),
        TextOption("class-map",
                   "Detector class names to ours, e.g. \"motorbike=motorcycle,van=car\" (on top "
                   "of the COCO and KITTI defaults; \"name=\" drops a name)"),
        NumberOption("min-score", "Drop 2D detections below this score", DefaultNumber(0.0)),
    };
}

ProposalSourceOptions ProposalSourceOptionsOf(const OptionValues& values,
                                              const GtProposalConfig& gt) {
    ProposalSourceOptions options;
    options.kind = ParseProposalKind(TextOf(values, "proposals", "gt"));
    options.gt = gt;
    options.gt.crop_frustums = false;  // the detector crops (and times) the frustums
    options.detections.crop_frustums = false;
    options.detections.min_score = NumberOf(values, "min-score", 0.0);
    options.class_map = TextOf(values, "class-map");
    if (options.kind == ProposalKind::kFile) {
        if (TextOf(values, "detections").empty()) {
            throw std::invalid_argument("--proposals file needs --detections");
        }
        options.file.path = TextOf(values, "detections");
        options.file.format = ParseDetectionFileFormat(TextOf(values, "detections-format", "auto"));
        options.file.missing_is_empty = true;
    }
    if (options.kind == ProposalKind::kDnn) {
        Detector2DConfig& dnn = options.dnn;
        dnn.input_width = int(IntOf(values, "dnn-input-width", dnn.input_width));
        dnn.fit_aspect = FlagOf(values, "dnn-fit-aspect");
        dnn.confidence_threshold = NumberOf(values, "dnn-confidence", dnn.confidence_threshold);
        dnn.threads = int(IntOf(values, "dnn-threads", dnn.threads));
        const std::vector<std::string> files = ListOf(values, "detector");
        if (files.size() == 2) {
            dnn.darknet_cfg = files[0];
            dnn.darknet_weights = files[1];
        } else if (files.size() == 1) {
            dnn.onnx = files[0];
        } else {
            throw std::invalid_argument(
                "--proposals dnn needs --detector CFG,WEIGHTS (Darknet) or --detector MODEL.onnx");
        }
    }
    return options;
}

}  // namespace frustum3d
