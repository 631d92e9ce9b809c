// Preprocessing, decoding and postprocessing of YOLO outputs: no model needed.

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "frustum3d/detectors2d/yolo.hpp"

namespace frustum3d {
namespace {

std::string ShapeText(const cv::Mat& m) {
    std::string text = "[";
    for (int i = 0; i < m.dims; ++i) {
        if (i > 0) text += ", ";
        text += std::to_string(m.size[i]);
    }
    text += "]";
    return text;
}

// A 2D float view of a [r, c] or [1, r, c] matrix.
cv::Mat As2D(const cv::Mat& output) {
    if (output.type() != CV_32F) {
        throw std::invalid_argument("YOLO output must be 32-bit float, got type " +
                                    std::to_string(output.type()));
    }
    if (output.dims == 2) return output;
    if (output.dims == 3 && output.size[0] == 1) {
        return cv::Mat(output.size[1], output.size[2], CV_32F, const_cast<uchar*>(output.data));
    }
    throw std::invalid_argument("YOLO output of shape " + ShapeText(output) +
                                " is not one image's [rows, columns]");
}

}  // namespace

Box2D InputTransform::ToImage(const Box2D& b) const {
    return {(b.x1 - pad_x) / scale_x, (b.y1 - pad_y) / scale_y, (b.x2 - pad_x) / scale_x,
            (b.y2 - pad_y) / scale_y};
}

Box2D InputTransform::ToInput(const Box2D& b) const {
    return {b.x1 * scale_x + pad_x, b.y1 * scale_y + pad_y, b.x2 * scale_x + pad_x,
            b.y2 * scale_y + pad_y};
}

InputTransform ComputeInputTransform(cv::Size image_size, cv::Size input_size, YoloResize resize) {
    if (image_size.width <= 0 || image_size.height <= 0 || input_size.width <= 0 ||
        input_size.height <= 0) {
        throw std::invalid_argument("ComputeInputTransform: empty image or input size");
    }
    InputTransform t;
    if (resize == YoloResize::kStretch) {
        t.scale_x = double(input_size.width) / image_size.width;
        t.scale_y = double(input_size.height) / image_size.height;
        return t;
    }
    if (resize != YoloResize::kLetterbox) {
        throw std::invalid_argument("ComputeInputTransform: resize must be letterbox or stretch");
    }
    const double scale = std::min(double(input_size.width) / image_size.width,
                                  double(input_size.height) / image_size.height);
    const int width = std::clamp(int(std::lround(image_size.width * scale)), 1, input_size.width);
    const int height =
        std::clamp(int(std::lround(image_size.height * scale)), 1, input_size.height);
    t.scale_x = double(width) / image_size.width;
    t.scale_y = double(height) / image_size.height;
    t.pad_x = double((input_size.width - width) / 2);
    t.pad_y = double((input_size.height - height) / 2);
    return t;
}

cv::Mat FitImageToInput(const cv::Mat& image, cv::Size input_size, YoloResize resize,
                        InputTransform* transform) {
    if (image.empty()) throw std::invalid_argument("FitImageToInput: empty image");
    *transform = ComputeInputTransform(image.size(), input_size, resize);
    const int width = int(std::lround(transform->scale_x * image.cols));
    const int height = int(std::lround(transform->scale_y * image.rows));
    cv::Mat resized;
    if (width == image.cols && height == image.rows) {
        resized = image;
    } else {
        cv::resize(image, resized, cv::Size(width, height), 0.0, 0.0, cv::INTER_LINEAR);
    }
    if (width == input_size.width && height == input_size.height) return resized;
    const int left = int(transform->pad_x);
    const int top = int(transform->pad_y);
    cv::Mat padded;
    cv::copyMakeBorder(resized, padded, top, input_size.height - height - top, left,
                       input_size.width - width - left, cv::BORDER_CONSTANT,
                       cv::Scalar(114, 114, 114));
    return padded;
}

std::vector<Detection2D> DecodeYolo(const cv::Mat& output, YoloLayout layout,
                                    const std::vector<std::string>& class_names,
                                    double confidence_threshold, cv::Size input_size) {
    const cv::Mat m = As2D(output);
    const int classes = int(class_names.size());
    if (classes <= 0) throw std::invalid_argument("DecodeYolo: no class names");
    if (layout == YoloLayout::kAuto) {
        if (m.rows == 4 + classes && m.cols > m.rows) {
            layout = YoloLayout::kYoloV8;
        } else if (m.cols == 5 + classes) {
            layout = YoloLayout::kYoloV5;
        } else if (m.cols == 4 + classes) {
            layout = YoloLayout::kYoloV8;
        } else {
            throw std::invalid_argument("YOLO output of shape " + ShapeText(output) + " fits no " +
                                        "layout for " + std::to_string(classes) + " classes");
        }
    }
    // v8 as [4 + C, N] is read column-wise; every other layout row-wise.
    const bool v8 = layout == YoloLayout::kYoloV8;
    const bool columns = v8 && m.rows == 4 + classes;
    const int attributes = v8 ? 4 + classes : 5 + classes;
    const int candidates = columns ? m.cols : m.rows;
    if ((columns ? m.rows : m.cols) != attributes) {
        throw std::invalid_argument("YOLO output of shape " + ShapeText(output) + " does not fit " +
                                    "the layout for " + std::to_string(classes) + " classes (" +
                                    std::to_string(attributes) + " values per candidate)");
    }
    const double sx = layout == YoloLayout::kDarknet ? input_size.width : 1.0;
    const double sy = layout == YoloLayout::kDarknet ? input_size.height : 1.0;
    const int first_class = v8 ? 4 : 5;
    std::vector<Detection2D> detections;
    std::vector<float> values(static_cast<size_t>(attributes));
    for (int i = 0; i < candidates; ++i) {
        if (columns) {
            for (int a = 0; a < attributes; ++a) values[size_t(a)] = m.at<float>(a, i);
        } else {
            const float* row = m.ptr<float>(i);
            std::copy(row, row + attributes, values.begin());
        }
        int best = 0;
        for (int c = 1; c < classes; ++c) {
            if (values[size_t(first_class + c)] > values[size_t(first_class + best)]) best = c;
        }
        double score = values[size_t(first_class + best)];
        if (layout == YoloLayout::kYoloV5) score *= values[4];
        if (!(score >= confidence_threshold)) continue;
        const double cx = values[0] * sx, cy = values[1] * sy;
        const double w = values[2] * sx, h = values[3] * sy;
        if (!std::isfinite(cx) || !std::isfinite(cy) || !(w > 0.0) || !(h > 0.0) ||
            !std::isfinite(w) || !std::isfinite(h)) {
            continue;
        }
        Detection2D detection;
        detection.box = Box2D{cx - 0.5 * w, cy - 0.5 * h, cx + 0.5 * w, cy + 0.5 * h};
        detection.score = std::min(score, 1.0);
        detection.label = class_names[size_t(best)];
        detections.push_back(std::move(detection));
    }
    return detections;
}

cv::Mat OutputOfImage(const cv::Mat& output, int index, int batch) {
    if (batch < 1 || index < 0 || index >= batch) {
        throw std::invalid_argument("OutputOfImage: image index out of range");
    }
    if (output.dims == 3 && output.size[0] == batch) {
        const size_t step = size_t(output.size[1]) * size_t(output.size[2]);
        return cv::Mat(output.size[1], output.size[2], CV_32F,
                       const_cast<float*>(output.ptr<float>()) + step * size_t(index));
    }
    if (output.dims == 2 && output.rows % batch == 0) {
        const int rows = output.rows / batch;
        return output.rowRange(index * rows, (index + 1) * rows);
    }
    throw std::invalid_argument("YOLO output of shape " + ShapeText(output) +
                                " does not split into " + std::to_string(batch) + " images");
}

std::vector<Detection2D> PostprocessYolo(const std::vector<cv::Mat>& outputs, YoloLayout layout,
                                         const std::vector<std::string>& class_names,
                                         double confidence_threshold, double nms_iou,
                                         cv::Size input_size, const InputTransform& transform,
                                         cv::Size image_size, int max_detections) {
    std::vector<Detection2D> candidates;
    const Box2D image_box{0.0, 0.0, double(image_size.width), double(image_size.height)};
    for (const cv::Mat& output : outputs) {
        for (Detection2D& d :
             DecodeYolo(output, layout, class_names, confidence_threshold, input_size)) {
            d.box = Intersect(transform.ToImage(d.box), image_box);
            if (!d.box.Empty()) candidates.push_back(std::move(d));
        }
    }
    std::vector<Detection2D> kept;
    for (int index : ClassWiseNms(candidates, nms_iou)) {
        if (int(kept.size()) >= max_detections) break;
        kept.push_back(candidates[size_t(index)]);
    }
    return kept;
}

}  // namespace frustum3d
