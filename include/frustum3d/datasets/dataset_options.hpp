#pragma once
// The dataset's named options (--dataset, --dataroot, --version, --split, --scenes, --time-part
// and the annotation filters) in one table, and what they make: DatasetOptions. The CLI's
// commands make their flags from the table; Python's open_dataset and evaluate_* give the same
// names.

#include <memory>
#include <string>
#include <vector>

#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/io/option_table.hpp"

namespace frustum3d {

/// The options in help order; `with_filters` adds --classes (default `classes`; empty: all),
/// --min-visibility, --min-lidar-points and --max-distance.
std::vector<OptionSpec> DatasetOptionTable(bool with_filters = true,
                                           const std::vector<std::string>& classes = {});

/// `base` with the options given: --max-distance 0 keeps every distance; --past-scans and
/// --past-scan-age (detect's) set the past scans. Throws std::invalid_argument naming an option
/// whose text is not of its kind.
DatasetOptions DatasetOptionsOf(const OptionValues& values, DatasetOptions base = {});

/// OpenDataset of --dataset at --dataroot with DatasetOptionsOf(values, base).
std::unique_ptr<Dataset> OpenDatasetOf(const OptionValues& values, DatasetOptions base = {});

}  // namespace frustum3d
