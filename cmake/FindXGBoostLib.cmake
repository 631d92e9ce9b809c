# Finds Debian's libxgboost-dev and defines XGBoost::XGBoost. Its own CMake config also imports the
# `xgboost` command-line program, which lives in another package, and fails without it; the library
# and C API header are all we use.
find_path(XGBOOSTLIB_INCLUDE_DIR NAMES xgboost/c_api.h)
find_library(XGBOOSTLIB_LIBRARY NAMES xgboost)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(XGBoostLib REQUIRED_VARS XGBOOSTLIB_LIBRARY
                                  XGBOOSTLIB_INCLUDE_DIR)
if(XGBoostLib_FOUND AND NOT TARGET XGBoost::XGBoost)
    add_library(XGBoost::XGBoost UNKNOWN IMPORTED)
    set_target_properties(XGBoost::XGBoost PROPERTIES IMPORTED_LOCATION "${XGBOOSTLIB_LIBRARY}"
                          INTERFACE_INCLUDE_DIRECTORIES "${XGBOOSTLIB_INCLUDE_DIR}")
endif()
