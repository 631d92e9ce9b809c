#pragma once
// Encodings shared by the report and the 3D viewer page: images (PNG, JPEG), base64, HTML text.

#include <opencv2/core.hpp>
#include <string>

namespace frustum3d {

/// `image` as PNG (`format` ".png") or JPEG (".jpg", `jpeg_quality` 0-100) bytes. Throws
/// DatasetError naming `what` when encoding fails.
std::string EncodeImage(const cv::Mat& image, const std::string& what,
                        const std::string& format = ".png", int jpeg_quality = 85);

/// RFC 4648 base64 with padding.
std::string Base64(const std::string& bytes);

/// Text with <, >, & and " escaped for HTML.
std::string EscapeHtml(const std::string& text);

}  // namespace frustum3d
