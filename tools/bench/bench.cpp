// zynqtag-bench's dispatcher, timing and report printing.
#include "bench.hpp"

#include "../common/json.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>

namespace zt::bench {
namespace {

using zt::tools::json_escape;

struct Mode {
    const char* help;
    ModeFn fn;
};

std::map<std::string, Mode>& modes() {
    static std::map<std::string, Mode> m;
    return m;
}

void usage() {
    std::fprintf(stderr,
                 "usage: zynqtag-bench MODE [--json] [--rounds N] [mode options]\nmodes:\n");
    for (const auto& [name, mode] : modes())
        std::fprintf(stderr, "  %-8s %s\n", name.c_str(), mode.help);
}

}  // namespace

Registrar::Registrar(const char* name, const char* help, ModeFn fn) {
    modes()[name] = {help, fn};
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
        std::printf("{\"mode\": \"%s\"", json_escape(mode_).c_str());
        for (const auto& [k, v] : info_)
            std::printf(", \"%s\": \"%s\"", json_escape(k).c_str(), json_escape(v).c_str());
        std::printf(", \"rows\": [");
        for (std::size_t i = 0; i < rows_.size(); ++i) {
            std::printf("%s{\"name\": \"%s\"", i ? ", " : "", json_escape(rows_[i].first).c_str());
            for (const auto& [col, v] : rows_[i].second)
                std::printf(", \"%s\": %.6g", json_escape(col).c_str(), v);
            std::printf("}");
        }
        std::printf("], \"ratios\": {");
        for (std::size_t i = 0; i < ratios_.size(); ++i)
            std::printf("%s\"%s\": %.4g", i ? ", " : "", json_escape(ratios_[i].first).c_str(),
                        ratios_[i].second);
        std::printf("}, \"targets\": {");
        for (std::size_t i = 0; i < targets_.size(); ++i)
            std::printf("%s\"%s\": %s", i ? ", " : "", json_escape(targets_[i].first).c_str(),
                        targets_[i].second ? "true" : "false");
        std::printf("}}\n");
        return;
    }
    std::printf("zynqtag-bench %s\n", mode_.c_str());
    for (const auto& [k, v] : info_)
        std::printf("  %s: %s\n", k.c_str(), v.c_str());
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
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        usage();
        return argc < 2 ? 2 : 0;
    }
    auto it = modes().find(argv[1]);
    if (it == modes().end()) {
        std::fprintf(stderr, "zynqtag-bench: unknown mode '%s'\n", argv[1]);
        usage();
        return 2;
    }
    Args args;
    for (int i = 2; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--json")) {
            args.json = true;
        } else if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc) {
            args.rounds = std::atoi(argv[++i]);
        } else {
            args.rest.emplace_back(argv[i]);
        }
    }
    try {
        return it->second.fn(args);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "zynqtag-bench %s: %s\n", argv[1], e.what());
        return 1;
    }
}
