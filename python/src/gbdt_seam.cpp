// The module's guard over the library's gbdt fit hook (SetGbdtFitHook, core/learners/gbdt.hpp).

#include "gbdt_seam.hpp"

#include <mutex>
#include <stdexcept>
#include <utility>

namespace frustum3d::python {
namespace {
std::mutex guard_mutex;
bool guard_installed = false;  // guarded by guard_mutex
}  // namespace

GbdtFitHookGuard::GbdtFitHookGuard(GbdtFitHook hook) {
    const std::lock_guard lock(guard_mutex);
    if (guard_installed) throw std::logic_error("gbdt: a fit hook is already installed");
    SetGbdtFitHook(std::move(hook));
    guard_installed = true;
}

GbdtFitHookGuard::~GbdtFitHookGuard() {
    const std::lock_guard lock(guard_mutex);
    SetGbdtFitHook({});
    guard_installed = false;
}

}  // namespace frustum3d::python
