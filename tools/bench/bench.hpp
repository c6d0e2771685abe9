// zynqtag-bench: one program, one mode per file. A mode registers itself with
// ZT_BENCH_MODE and prints its figures through Report, as a table for people
// or (with --json) as one JSON object for scripts. Candidates are timed side
// by side in one run: rounds interleave them, so machine noise hits all alike.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "output.hpp"

namespace CLI {
class App;
}

namespace zt::bench {

struct Args {
    bool json = false;  // --json: print one JSON object
    int rounds = 0;     // --rounds N (0: the mode's default)
};

using ModeFn = int (*)(const Args&);
// Declares a mode's own options on its CLI11 app (tools/common/cli.hpp), bound
// to the mode's variables; --help lists them. A mode without one takes no
// arguments but --json and --rounds.
using OptionsFn = void (*)(CLI::App&);

struct Registrar {
    Registrar(const char* name, const char* help, ModeFn fn, OptionsFn options = nullptr);
};

#define ZT_BENCH_MODE(name, help, fn) \
    static const ::zt::bench::Registrar zt_bench_registrar_##fn(name, help, fn)
#define ZT_BENCH_MODE_OPTIONS(name, help, fn, options) \
    static const ::zt::bench::Registrar zt_bench_registrar_##fn(name, help, fn, options)

// Timing of one candidate over the rounds, in milliseconds.
struct Timing {
    double median_ms = 0;
    double min_ms = 0;
    double p90_ms = 0;
    int samples = 0;
};

struct Candidate {
    std::string name;
    std::function<void()> run;  // one unit of work (e.g. one frame)
};

// Runs one warm-up call of each candidate, then `rounds` rounds in which every
// candidate runs, in rotating order, a back-to-back batch of calls lasting about
// kBatchMs (one call if it alone is longer). Each sample is the mean call time of
// one batch: a candidate is timed in its steady state, as frames follow each
// other in a camera pipeline, not right after another candidate evicted its
// cache lines. Interleaving the rounds keeps machine-load swings common to all.
// Returns one Timing per candidate.
constexpr double kBatchMs = 2.0;
std::vector<Timing> compare(const std::vector<Candidate>& candidates, int rounds);

// A table of rows with named numeric columns, plus ratios and notes.
class Report {
  public:
    explicit Report(std::string mode) : mode_(std::move(mode)) {}
    void info(const std::string& key, const std::string& value) { info_.emplace_back(key, value); }
    void info(const std::string& key, const char* value) { info_.emplace_back(key, value); }
    // A number stays a number in --json (null when not finite).
    void info(const std::string& key, double value) {
        info_.emplace_back(key, tools::number(value));
    }
    void info(const std::string& key, int value) { info_.emplace_back(key, value); }
    void row(const std::string& name, std::vector<std::pair<std::string, double>> cols) {
        rows_.emplace_back(name, std::move(cols));
    }
    void ratio(const std::string& name, double value) { ratios_.emplace_back(name, value); }
    // A pass/fail target the bench checks (printed; the exit status reflects it).
    void target(const std::string& name, bool met) { targets_.emplace_back(name, met); }
    bool all_targets_met() const;
    void print(bool json) const;

  private:
    std::string mode_;
    std::vector<std::pair<std::string, tools::Json>> info_;
    std::vector<std::pair<std::string, std::vector<std::pair<std::string, double>>>> rows_;
    std::vector<std::pair<std::string, double>> ratios_;
    std::vector<std::pair<std::string, bool>> targets_;
};

}  // namespace zt::bench
