"""pytest setup of the frustum3d module's tests: a run whose every test skipped (e.g. ../shared is
absent) exits with 77, which ctest reports as a skip (SKIP_RETURN_CODE in python/CMakeLists.txt)."""


def pytest_sessionfinish(session, exitstatus):
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is None or exitstatus != 0:
        return
    stats = reporter.stats
    if stats.get("skipped") and not stats.get("passed"):
        session.exitstatus = 77
