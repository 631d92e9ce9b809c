#pragma once
// What the frustum3d commands share: flags made from the library's option tables, the run's
// dataset and proposal flags, and a progress bar.

#include <CLI/CLI.hpp>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "frustum3d/detectors2d/proposal_sources.hpp"
#include "frustum3d/io/option_table.hpp"
#include "frustum3d/workflows/run.hpp"

namespace frustum3d::cli {

/// The --name flags of option tables on one command (help, default, kind, range, checks), and
/// the values given, for the table's functions (DatasetOptionsOf, DetectJobOf, ...).
class OptionFlags {
  public:
    void Add(CLI::App* command, const std::vector<OptionSpec>& table);
    OptionValues Values() const;

    struct Bound {
        OptionSpec spec;
        CLI::Option* option = nullptr;
        std::string text;
        int integer = 0;
        uint64_t whole = 0;
        double number = 0.0;
        bool flag = false;
        std::vector<std::string> list;
    };

  private:
    std::deque<Bound> bound_;  // stable addresses: CLI11 writes into them
};

/// The flags of the dataset, its ground-truth proposals and the proposal source (observe, train,
/// eval, experiment, detect, view), with the command's own tables added after them.
struct DatasetFlags {
    OptionFlags flags;

    /// `classes`: --classes' default; `purpose` completes --proposals' help. Register is
    /// RegisterDataset (the dataset and its ground-truth proposals), then RegisterSources.
    void Register(CLI::App* command, const std::vector<std::string>& classes,
                  const std::string& purpose);
    void RegisterDataset(CLI::App* command, const std::vector<std::string>& classes);
    void RegisterSources(CLI::App* command, const std::string& purpose);
    /// The run of the values given (DatasetRunOf); a proposal source made into `source` (always
    /// with `always_source`, else only when not gt).
    DatasetRun Run(std::unique_ptr<ProposalSource>* source, bool always_source = false) const;

  private:
    std::vector<std::string> classes_;
};

/// A one-line progress bar on stderr, drawn only when stderr is a terminal.
class ProgressBar {
  public:
    explicit ProgressBar(std::string label);
    ~ProgressBar();
    void Update(size_t done, size_t total);
    /// Update as a callback.
    std::function<void(size_t, size_t)> Callback();

  private:
    std::string label_;
    bool enabled_;
    int last_permille_ = -1;
};

void RegisterInfo(CLI::App* app);
void RegisterFixture(CLI::App* app);
void RegisterSynth(CLI::App* app);
void RegisterPipeline(CLI::App* app);
void RegisterDetect(CLI::App* app);
void RegisterReport(CLI::App* app);
void RegisterView(CLI::App* app);
void RegisterEvaluate(CLI::App* app);

}  // namespace frustum3d::cli
