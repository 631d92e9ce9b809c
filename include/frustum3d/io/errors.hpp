#pragma once
// The error every reader and loader throws for bad input: it names the file and the problem.

#include <stdexcept>
#include <string>

namespace frustum3d {

class DatasetError : public std::runtime_error {
  public:
    DatasetError(const std::string& path, const std::string& problem)
        : std::runtime_error(path + ": " + problem), path_(path) {}
    const std::string& path() const { return path_; }

  private:
    std::string path_;
};

}  // namespace frustum3d
