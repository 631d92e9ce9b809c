// PCL 1.13's pcl::ESFEstimation on the clouds test_esf dumps, under controlled random streams.
//
//   pcl_esf_reference CLOUDS.bin OUT.bin
//
// PCL draws its triplets with rand() after srand(time(nullptr)) on every compute call. This
// program defines time, srand and rand itself; the executable exports them (ENABLE_EXPORTS), so
// they interpose libc's for libpcl_features too. Two modes:
//  - glibc: time() returns the chosen seed and srand/rand forward to libc, so PCL runs exactly
//    as shipped, with srand(seed) instead of srand(now);
//  - stream: rand() returns the top 31 bits of frustum3d's SeededRng(seed) (core/base/random.hpp),
//    the stream frustum3d::ComputeEsf draws its triplet indices from (index = value % n). PCL
//    and frustum3d then sample the same triplets, so their vectors must agree up to rounding.
//
// Output: see tests/test_esf.cpp (ReadPclReference) and README.md.

#include <dlfcn.h>
#include <pcl/features/esf.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/core/base/random.hpp"

namespace {

enum class Mode { kGlibc, kStream };
Mode g_mode = Mode::kGlibc;
time_t g_time_seed = 0;
std::optional<frustum3d::SeededRng> g_stream;

template <class Fn>
Fn Real(const char* name) {
    void* symbol = dlsym(RTLD_NEXT, name);
    if (symbol == nullptr) {
        std::fprintf(stderr, "no libc %s\n", name);
        std::abort();
    }
    return reinterpret_cast<Fn>(symbol);
}

}  // namespace

extern "C" {
time_t time(time_t* out) {
    if (out != nullptr) *out = g_time_seed;
    return g_time_seed;
}
void srand(unsigned seed) {
    if (g_mode == Mode::kGlibc) Real<void (*)(unsigned)>("srand")(seed);
}
int rand() {
    if (g_mode == Mode::kStream) return int(g_stream->Next() >> 33);
    return Real<int (*)()>("rand")();
}
}

namespace {

struct Cloud {
    std::string name;
    std::vector<float> xyz;
};

template <class T>
T Read(std::istream& in) {
    T value{};
    in.read(reinterpret_cast<char*>(&value), sizeof value);
    if (!in) throw std::runtime_error("truncated clouds file");
    return value;
}

template <class T>
void Write(std::ostream& out, const T& value) {
    out.write(reinterpret_cast<const char*>(&value), sizeof value);
}

std::vector<Cloud> ReadClouds(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open " + path);
    char magic[8];
    in.read(magic, 8);
    if (!in || std::memcmp(magic, "F3ESFCL1", 8) != 0) throw std::runtime_error("not a cloud file");
    const auto count = Read<uint32_t>(in);
    std::vector<Cloud> clouds(count);
    for (Cloud& cloud : clouds) {
        cloud.name.resize(Read<uint16_t>(in));
        in.read(cloud.name.data(), std::streamsize(cloud.name.size()));
        cloud.xyz.resize(size_t(Read<uint32_t>(in)) * 3);
        in.read(reinterpret_cast<char*>(cloud.xyz.data()),
                std::streamsize(cloud.xyz.size() * sizeof(float)));
        if (!in) throw std::runtime_error("truncated clouds file");
    }
    return clouds;
}

std::vector<float> PclEsf(const Cloud& cloud) {
    auto pc = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (size_t i = 0; i < cloud.xyz.size(); i += 3) {
        pc->push_back(pcl::PointXYZ(cloud.xyz[i], cloud.xyz[i + 1], cloud.xyz[i + 2]));
    }
    pcl::ESFEstimation<pcl::PointXYZ, pcl::ESFSignature640> esf;
    esf.setInputCloud(pc);
    pcl::PointCloud<pcl::ESFSignature640> out;
    esf.compute(out);
    if (out.size() != 1) throw std::runtime_error("PCL gave no descriptor for " + cloud.name);
    return std::vector<float>(out[0].histogram, out[0].histogram + 640);
}

// Identifies the exact cloud, so that the test knows it re-extracted the same points.
uint64_t Fnv1a(const std::vector<float>& xyz) {
    uint64_t hash = 0xcbf29ce484222325ull;
    const auto* bytes = reinterpret_cast<const unsigned char*>(xyz.data());
    for (size_t i = 0; i < xyz.size() * sizeof(float); ++i) {
        hash = (hash ^ bytes[i]) * 0x100000001b3ull;
    }
    return hash;
}

// 640 values as a float scale and uint16 fractions of it: 1.3 KB per vector, error < 8e-6 of
// the largest bin, far below the sampling noise the test measures.
void WriteVector(std::ostream& out, const std::vector<float>& v) {
    float top = 0.0f;
    for (float x : v) top = std::max(top, x);
    Write(out, top);
    for (float x : v) {
        Write(out, uint16_t(top > 0.0f ? std::lround(x / top * 65535.0f) : 0));
    }
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: pcl_esf_reference CLOUDS.bin OUT.bin\n";
        return 2;
    }
    // The seeds of the three vectors per cloud; the test knows them from the file.
    const uint64_t stream_seed = 1;
    const uint32_t glibc_seeds[2] = {1001, 2002};
    const std::vector<Cloud> clouds = ReadClouds(argv[1]);
    std::ofstream out(argv[2], std::ios::binary);
    out.write("F3ESFRF1", 8);
    Write(out, uint32_t(clouds.size()));
    Write(out, stream_seed);
    Write(out, glibc_seeds[0]);
    Write(out, glibc_seeds[1]);
    for (const Cloud& cloud : clouds) {
        Write(out, uint16_t(cloud.name.size()));
        out.write(cloud.name.data(), std::streamsize(cloud.name.size()));
        Write(out, uint32_t(cloud.xyz.size() / 3));
        Write(out, Fnv1a(cloud.xyz));
        g_mode = Mode::kStream;
        g_stream.emplace(stream_seed);
        WriteVector(out, PclEsf(cloud));
        g_mode = Mode::kGlibc;
        for (uint32_t seed : glibc_seeds) {
            g_time_seed = time_t(seed);
            WriteVector(out, PclEsf(cloud));
        }
        std::cout << cloud.name << " " << cloud.xyz.size() / 3 << " points\n";
    }
    if (!out) throw std::runtime_error("cannot write " + std::string(argv[2]));
    return 0;
}
