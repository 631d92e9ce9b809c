#include "encoding.hpp"

#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "frustum3d/io/errors.hpp"

namespace frustum3d {

std::string EncodeImage(const cv::Mat& image, const std::string& what, const std::string& format,
                        int jpeg_quality) {
    std::vector<uchar> bytes;
    std::vector<int> params;
    if (format == ".jpg") params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
    if (!cv::imencode(format, image, bytes, params)) {
        throw DatasetError(what, format.substr(1) + " encoding failed");
    }
    return std::string(bytes.begin(), bytes.end());
}

std::string Base64(const std::string& bytes) {
    static const char* alphabet =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3) {
        const unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8 |
                           (unsigned char)bytes[i + 2];
        for (const int shift : {18, 12, 6, 0}) out += alphabet[(v >> shift) & 63];
    }
    if (i < bytes.size()) {
        unsigned v = (unsigned char)bytes[i] << 16;
        if (i + 1 < bytes.size()) v |= (unsigned char)bytes[i + 1] << 8;
        out += alphabet[(v >> 18) & 63];
        out += alphabet[(v >> 12) & 63];
        out += i + 1 < bytes.size() ? alphabet[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

std::string EscapeHtml(const std::string& text) {
    std::string out;
    for (const char c : text) {
        switch (c) {
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '&':
                out += "&amp;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

}  // namespace frustum3d
