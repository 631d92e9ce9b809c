#include "frustum3d/io/npy.hpp"

#include <bit>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "frustum3d/io/errors.hpp"

namespace frustum3d {
namespace {

static_assert(std::endian::native == std::endian::little, "the .npy writer assumes little endian");

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;
constexpr size_t kPreamble = kMagicSize + 2 + 2;  // magic, version, header length
// A header larger than this is not one we wrote (NumPy's own limit for version 1.0 is 65535).
constexpr size_t kMaxHeader = 4096;

int64_t CountOf(const std::vector<int64_t>& shape) {
    int64_t count = 1;
    for (const int64_t n : shape) {
        if (n < 0 || (n > 0 && count > std::numeric_limits<int64_t>::max() / n)) return -1;
        count *= n;
    }
    return count;
}

}  // namespace

std::string NpyHeader(const std::string& descr, const std::vector<int64_t>& shape) {
    std::string dims;  // "()", "(3,)", "(3, 4)": Python's tuples
    for (size_t i = 0; i < shape.size(); ++i) dims += (i ? ", " : "") + std::to_string(shape[i]);
    if (shape.size() == 1) dims += ",";
    std::string header =
        "{'descr': '" + descr + "', 'fortran_order': False, 'shape': (" + dims + "), }";
    // Pad with spaces to a multiple of 64 bytes in all, ending with a newline.
    const size_t total = kPreamble + header.size() + 1;
    header.append((64 - total % 64) % 64, ' ');
    header += '\n';
    std::string out(kMagic, kMagicSize);
    out += char(1);
    out += char(0);
    out += char(header.size() & 0xff);
    out += char(header.size() >> 8);
    return out + header;
}

namespace {

template <typename T, typename V>
std::string Payload(const std::vector<V>& values) {
    std::string out(values.size() * sizeof(T), '\0');
    for (size_t i = 0; i < values.size(); ++i) {
        const T value = T(values[i]);
        std::memcpy(out.data() + i * sizeof(T), &value, sizeof(T));
    }
    return out;
}

// The text between `key': ` and the next `stop` in the header dictionary.
std::string Field(const std::string& header, const std::string& key, char stop,
                  const std::string& path) {
    const std::string quoted = "'" + key + "':";
    const size_t at = header.find(quoted);
    if (at == std::string::npos) throw DatasetError(path, "npy header has no '" + key + "'");
    size_t begin = at + quoted.size();
    while (begin < header.size() && header[begin] == ' ') ++begin;
    const size_t end = header.find(stop, begin + 1);
    if (end == std::string::npos) throw DatasetError(path, "npy header field '" + key + "' is cut");
    return header.substr(begin, end - begin + 1);
}

std::vector<int64_t> ParseShape(const std::string& text, const std::string& path) {
    // text is "(a, b, ...)" with an optional trailing comma.
    std::vector<int64_t> shape;
    size_t i = 1;
    while (i < text.size() && text[i] != ')') {
        while (i < text.size() && (text[i] == ' ' || text[i] == ',')) ++i;
        if (i >= text.size() || text[i] == ')') break;
        size_t used = 0;
        try {
            shape.push_back(std::stoll(text.substr(i), &used));
        } catch (const std::exception&) {
            throw DatasetError(path, "npy shape '" + text + "' is not a tuple of integers");
        }
        if (shape.back() < 0) throw DatasetError(path, "npy shape '" + text + "' is negative");
        i += used;
    }
    return shape;
}

}  // namespace

int64_t NpyArray::Count() const { return CountOf(shape); }

std::string NpyBytes(const std::vector<double>& values, const std::vector<int64_t>& shape) {
    if (CountOf(shape) != int64_t(values.size())) {
        throw std::invalid_argument("npy: " + std::to_string(values.size()) +
                                    " values do not fill the shape");
    }
    return NpyHeader("<f8", shape) + Payload<double>(values);
}

std::string NpyBytes(const std::vector<int64_t>& values, const std::vector<int64_t>& shape,
                     const std::string& descr) {
    if (CountOf(shape) != int64_t(values.size())) {
        throw std::invalid_argument("npy: " + std::to_string(values.size()) +
                                    " values do not fill the shape");
    }
    if (descr == "<i8") return NpyHeader(descr, shape) + Payload<int64_t>(values);
    if (descr != "<i4") throw std::invalid_argument("npy: cannot write dtype " + descr);
    for (const int64_t v : values) {
        if (v < std::numeric_limits<int32_t>::min() || v > std::numeric_limits<int32_t>::max()) {
            throw std::invalid_argument("npy: " + std::to_string(v) + " does not fit int32");
        }
    }
    return NpyHeader(descr, shape) + Payload<int32_t>(values);
}

NpyArray ParseNpy(const std::string& bytes, const std::string& path) {
    if (bytes.size() < kPreamble || bytes.compare(0, kMagicSize, kMagic, kMagicSize) != 0) {
        throw DatasetError(path, "not a .npy file (no NUMPY magic)");
    }
    if (bytes[6] != 1) throw DatasetError(path, "npy format version other than 1.0");
    const size_t header_size = size_t(uint8_t(bytes[8])) | size_t(uint8_t(bytes[9])) << 8;
    if (header_size > kMaxHeader || kPreamble + header_size > bytes.size()) {
        throw DatasetError(path, "npy header is cut or too long");
    }
    const std::string header = bytes.substr(kPreamble, header_size);
    NpyArray array;
    const std::string descr = Field(header, "descr", '\'', path);
    array.descr = descr.substr(1, descr.size() - 2);
    if (Field(header, "fortran_order", 'e', path) != "False") {
        throw DatasetError(path, "npy array in Fortran order (C order expected)");
    }
    array.shape = ParseShape(Field(header, "shape", ')', path), path);
    const int64_t count = array.Count();
    size_t item = 0;
    if (array.descr == "<f8" || array.descr == "<i8") {
        item = 8;
    } else if (array.descr == "<i4") {
        item = 4;
    } else {
        throw DatasetError(path, "npy dtype '" + array.descr + "' (expected <f8, <i4 or <i8)");
    }
    const size_t payload = bytes.size() - kPreamble - header_size;
    if (count < 0 || uint64_t(count) > payload / item || payload != size_t(count) * item) {
        throw DatasetError(path, "npy payload of " + std::to_string(payload) +
                                     " bytes does not match its shape (truncated file?)");
    }
    const char* data = bytes.data() + kPreamble + header_size;
    // An empty vector's data() may be null, and memcpy from or to null is undefined even for 0
    // bytes (a store's cues.npy of 0 rows).
    if (array.descr == "<f8") {
        array.f8.resize(size_t(count));
        if (payload > 0) std::memcpy(array.f8.data(), data, payload);
    } else if (array.descr == "<i8") {
        array.ints.resize(size_t(count));
        if (payload > 0) std::memcpy(array.ints.data(), data, payload);
    } else {
        array.ints.resize(size_t(count));
        for (int64_t i = 0; i < count; ++i) {
            int32_t v;
            std::memcpy(&v, data + size_t(i) * 4, 4);
            array.ints[size_t(i)] = v;
        }
    }
    return array;
}

}  // namespace frustum3d
