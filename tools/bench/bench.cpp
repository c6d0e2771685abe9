// zynqtag-bench's dispatcher, timing and report printing.
#include "bench.hpp"

#include "cli.hpp"
#include "media.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>

namespace zt::bench {
namespace {

struct Mode {
    const char* help;
    ModeFn fn;
    OptionsFn options;
};

std::map<std::string, Mode>& modes() {
    static std::map<std::string, Mode> m;
    return m;
}

}  // namespace

Registrar::Registrar(const char* name, const char* help, ModeFn fn, OptionsFn options) {
    modes()[name] = {help, fn, options};
}

std::vector<Timing> compare(const std::vector<Candidate>& candidates, int rounds) {
    using clock = std::chrono::steady_clock;
    const std::size_t n = candidates.size();
    std::vector<std::vector<double>> samples(n);
    std::vector<int> batch(n, 1);
    for (std::size_t i = 0; i < n; ++i) {
        candidates[i].run();  // warm-up: first-touch allocation, caches
        const auto t0 = clock::now();
        candidates[i].run();  // sizes the batch
        const double once = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
        batch[i] = std::clamp(static_cast<int>(kBatchMs / std::max(once, 1e-6)), 1, 1000);
    }
    for (int r = 0; r < rounds; ++r) {
        for (std::size_t k = 0; k < n; ++k) {
            const std::size_t i = (k + static_cast<std::size_t>(r)) % n;
            const auto t0 = clock::now();
            for (int b = 0; b < batch[i]; ++b)
                candidates[i].run();
            const auto t1 = clock::now();
            samples[i].push_back(std::chrono::duration<double, std::milli>(t1 - t0).count() /
                                 batch[i]);
        }
    }
    std::vector<Timing> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        auto& s = samples[i];
        if (s.empty())
            continue;
        std::sort(s.begin(), s.end());
        out[i].samples = static_cast<int>(s.size());
        out[i].min_ms = s.front();
        out[i].median_ms = s[s.size() / 2];
        out[i].p90_ms = s[std::min(s.size() - 1, s.size() * 9 / 10)];
    }
    return out;
}

bool Report::all_targets_met() const {
    return std::all_of(targets_.begin(), targets_.end(), [](const auto& t) { return t.second; });
}

void Report::print(bool json) const {
    if (json) {
        tools::Json j;
        j["schema"] = tools::kJsonSchema;
        j["mode"] = mode_;
        for (const auto& [k, v] : info_)
            j[k] = v;
        tools::Json rows = tools::Json::array();
        for (const auto& [name, cols] : rows_) {
            tools::Json r;
            r["name"] = name;
            for (const auto& [col, v] : cols)
                r[col] = tools::number(v);
            rows.push_back(std::move(r));
        }
        j["rows"] = std::move(rows);
        tools::Json ratios = tools::Json::object();
        for (const auto& [k, v] : ratios_)
            ratios[k] = tools::number(v);
        j["ratios"] = std::move(ratios);
        tools::Json targets = tools::Json::object();
        for (const auto& [k, met] : targets_)
            targets[k] = met;
        j["targets"] = std::move(targets);
        tools::print_line(j);
        return;
    }
    std::printf("zynqtag-bench %s\n", mode_.c_str());
    for (const auto& [k, v] : info_)
        std::printf("  %s: %s\n", k.c_str(),
                    v.is_string()   ? v.get<std::string>().c_str()
                    : v.is_number() ? tools::format_number(v.get<double>()).c_str()
                                    : v.dump().c_str());
    if (!rows_.empty()) {
        std::size_t w = 4;
        for (const auto& r : rows_)
            w = std::max(w, r.first.size());
        std::printf("\n  %-*s", static_cast<int>(w), "");
        for (const auto& [col, v] : rows_.front().second)
            std::printf(" %12s", col.c_str());
        std::printf("\n");
        for (const auto& r : rows_) {
            std::printf("  %-*s", static_cast<int>(w), r.first.c_str());
            for (const auto& [col, v] : r.second)
                std::printf(" %12.4g", v);
            std::printf("\n");
        }
    }
    if (!ratios_.empty()) {
        std::printf("\n  ratios:\n");
        for (const auto& [k, v] : ratios_)
            std::printf("    %-50s %8.3g\n", k.c_str(), v);
    }
    if (!targets_.empty()) {
        std::printf("\n  targets:\n");
        for (const auto& [k, met] : targets_)
            std::printf("    %-50s %s\n", k.c_str(), met ? "met" : "NOT MET");
    }
}

}  // namespace zt::bench

int main(int argc, char** argv) {
    using namespace zt::bench;
    zt::tools::quiet_opencv();
    auto app = zt::tools::make_app("zynqtag-bench",
                                   "Benchmarks side by side in one run, one MODE at a time; "
                                   "`zynqtag-bench MODE --help` for a mode's options.");
    app->require_subcommand(1, 1);
    Args args;
    std::map<CLI::App*, const Mode*> by_app;
    for (const auto& [name, mode] : modes()) {
        CLI::App* sub = zt::tools::add_mode(*app, name, mode.help);
        sub->add_flag("--json", args.json, "print one JSON object (docs/cli.md)");
        sub->add_option("--rounds", args.rounds, "timing rounds (0: the mode's default)")
            ->type_name("N")
            ->check(zt::tools::range(0, 1e6, true));
        if (mode.options)
            mode.options(*sub);
        by_app[sub] = &mode;
    }
    app->footer("\nExit status: 0 ok, 1 a run failed or a target was not met, 2 usage.\n");
    return zt::tools::run(*app, argc, argv, [&] {
        for (auto& [sub, mode] : by_app)
            if (sub->parsed())
                return mode->fn(args);
        return 2;
    });
}
