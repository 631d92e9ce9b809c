#pragma once
// The viewer's script (three.js and viewer/src, bundled by esbuild at build time). CMake generates
// its definition: the embedded bundle, or an empty one when FRUSTUM3D_BUILD_VIEWER is off
// (cmake/Frustum3dViewer.cmake).

#include <string_view>

namespace frustum3d {

/// The minified IIFE script; empty when the viewer is not built.
std::string_view ViewerBundle();

}  // namespace frustum3d
