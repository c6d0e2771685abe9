#include "cli.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <exception>

#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/error.hpp>

#ifndef ZT_VERSION
#error "ZT_VERSION must be the project version"
#endif

namespace zt::tools {
namespace {

bool g_quiet = false;

// The value as a double, or false when it is not a whole number string.
bool to_double(const std::string& s, double& v) {
    if (s.empty())
        return false;
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return *end == '\0' && std::isfinite(v);
}

// Help like the tools people know: "  --sigma S   blur sigma in pixels, 0..2
// (default 0.8)", descriptions wrapped to 80 columns, no "TEXT=[]" noise.
class Formatter : public CLI::Formatter {
  public:
    static constexpr std::size_t kColumn = 26, kWidth = 80;
    Formatter() {
        column_width(kColumn);
        label("REQUIRED", "");
    }
    std::string make_option_opts(const CLI::Option* opt) const override {
        if (opt->get_positional() || opt->get_type_size() == 0)
            return "";
        std::string t = opt->get_type_name();
        t = t.substr(0, t.find(':'));
        return t.empty() ? "" : " " + t;
    }
    std::string make_option_desc(const CLI::Option* opt) const override {
        std::string d = opt->get_description();
        std::string extra;
        const std::string t = opt->get_type_name();
        const std::size_t colon = t.find(':');
        if (colon != std::string::npos)
            extra = t.substr(colon + 1);
        const std::string def = opt->get_default_str();
        if (opt->get_type_size() != 0 && !opt->get_positional() && !def.empty() && def != "[]" &&
            def != "\"\"")
            extra += (extra.empty() ? "default " : ", default ") + def;
        if (!extra.empty())
            d += " (" + extra + ")";
        return wrap(d, kWidth - kColumn);
    }
    // The usage line first, then what the program does.
    std::string make_description(const CLI::App*) const override { return ""; }
    std::string make_usage(const CLI::App* app, std::string name) const override {
        std::string u = CLI::Formatter::make_usage(app, name);
        const std::string d = app->get_description();
        return d.empty() ? u : u + wrap(d, kWidth) + "\n";
    }

    static std::string wrap(const std::string& text, std::size_t width) {
        std::string out, line, word;
        auto flush_word = [&] {
            if (word.empty())
                return;
            if (!line.empty() && line.size() + 1 + word.size() > width) {
                out += line + "\n";
                line.clear();
            }
            line += (line.empty() ? "" : " ") + word;
            word.clear();
        };
        for (char c : text) {
            if (c == ' ') {
                flush_word();
            } else if (c == '\n') {
                flush_word();
                out += line + "\n";
                line.clear();
            } else {
                word += c;
            }
        }
        flush_word();
        return out + line;
    }
};

}  // namespace

const char* version() {
    return ZT_VERSION;
}

std::string format_number(double v) {
    if (std::isnan(v))
        return "nan";
    if (std::isinf(v))
        return v > 0 ? "inf" : "-inf";
    char buf[40];
    if (v == std::floor(v) && std::abs(v) < 1e15) {  // whole numbers in full: 1000000
        std::snprintf(buf, sizeof buf, "%.0f", v);
        return buf;
    }
    for (int prec = 1; prec <= 17; ++prec) {
        std::snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (std::strtod(buf, nullptr) == v)
            break;
    }
    return buf;
}

bool quiet() {
    return g_quiet;
}
void set_quiet(bool q) {
    g_quiet = q;
}

CLI::Validator range(double lo, double hi, bool integer) {
    const std::string what = integer ? "an integer" : "a number";
    const std::string desc = what + " in " + format_number(lo) + ".." + format_number(hi);
    return CLI::Validator(
        [=](std::string& s) -> std::string {
            double v = 0;
            if (!to_double(s, v) || !(v >= lo && v <= hi) || (integer && v != std::floor(v)))
                return "expected " + desc + ", got '" + s + "'";
            return {};
        },
        format_number(lo) + ".." + format_number(hi));
}

CLI::Validator above(double lo) {
    return CLI::Validator(
        [=](std::string& s) -> std::string {
            double v = 0;
            if (!to_double(s, v) || !(v > lo))
                return "expected a number > " + format_number(lo) + ", got '" + s + "'";
            return {};
        },
        "> " + format_number(lo));
}

CLI::Validator one_of(const std::vector<std::string>& choices) {
    std::string list;
    for (const auto& c : choices)
        list += (list.empty() ? "" : ", ") + c;
    std::string alts;
    for (const auto& c : choices)
        alts += (alts.empty() ? "" : "|") + c;
    return CLI::Validator(
        [=](std::string& s) -> std::string {
            for (const auto& c : choices)
                if (s == c)
                    return {};
            return "expected one of " + list + ", got '" + s + "'";
        },
        alts);
}

CLI::Validator frame_size() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            try {
                int w = 0, h = 0;
                parse_frame_size(s, w, h);
                return {};
            } catch (const InvalidArgument& e) {
                return e.what();
            }
        },
        "");
}

namespace {

void conventions(CLI::App& app) {
    app.formatter(std::make_shared<Formatter>());
    app.option_defaults()->always_capture_default();
    app.add_flag_callback(
        "-q,--quiet", [] { set_quiet(true); },
        "no progress and no notes on stderr (errors are still printed)");
}

}  // namespace

std::unique_ptr<CLI::App> make_app(const std::string& name, const std::string& description) {
    auto app = std::make_unique<CLI::App>(description, name);
    app->set_version_flag("--version", std::string(name) + " " + version(),
                          "print the version and exit");
    app->set_help_flag("-h,--help", "print this help and exit");
    conventions(*app);
    return app;
}

CLI::App* add_mode(CLI::App& app, const std::string& name, const std::string& description) {
    CLI::App* m = app.add_subcommand(name, description);
    m->set_help_flag("-h,--help", "print this mode's help and exit");
    m->formatter(std::make_shared<Formatter>());
    m->option_defaults()->always_capture_default();
    m->add_flag_callback(
        "-q,--quiet", [] { set_quiet(true); },
        "no progress and no notes on stderr (errors are still printed)");
    return m;
}

int run(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
    const std::string prog = app.get_name();
    auto usage_error = [&](const std::string& msg) {
        std::fprintf(stderr, "%s: %s\nTry '%s --help' for more information.\n", prog.c_str(),
                     msg.c_str(), prog.c_str());
        return 2;
    };
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        // CLI11's help() is the one of the mode given, when there is one
        std::fputs(app.help().c_str(), stdout);
        return 0;
    } catch (const CLI::CallForAllHelp&) {
        std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
        return 0;
    } catch (const CLI::CallForVersion& e) {
        std::printf("%s\n", e.what());
        return 0;
    } catch (const CLI::Success&) {
        return 0;  // an option that did its work (--list-families)
    } catch (const CLI::ParseError& e) {
        return usage_error(e.what());
    }
    try {
        return body();
    } catch (const CLI::ParseError& e) {
        return usage_error(e.what());
    } catch (const zt::InvalidArgument& e) {
        // options whose values only the library can check (a camera string,
        // a family name): a usage error too
        return usage_error(e.what());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", prog.c_str(), e.what());
        return 1;
    }
}

void check_calibration_size(const CameraModel& cam, const std::string& source, int width,
                            int height) {
    if (cam.width <= 0 || cam.height <= 0 || (cam.width == width && cam.height == height))
        return;
    throw IoError(std::to_string(width) + "x" + std::to_string(height) +
                  " frame, but the calibration (" + source + ") is for " +
                  std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                  " images (calibrate at this size, or give the frame size it was made for)");
}

Progress::Progress(std::string label)
    : label_(std::move(label)), on_(!quiet() && ::isatty(STDERR_FILENO)) {}

Progress::~Progress() {
    done();
}

void Progress::update(long done, long total) {
    if (!on_)
        return;
    shown_ = true;
    if (total > 0) {
        const int pct = static_cast<int>(100.0 * static_cast<double>(done) / total);
        std::fprintf(stderr, "\r%s: [%-40.*s] %3d%% %ld/%ld", label_.c_str(), pct * 40 / 100,
                     "########################################", pct, done, total);
    } else {
        std::fprintf(stderr, "\r%s: frame %ld", label_.c_str(), done);
    }
    std::fflush(stderr);
}

void Progress::done() {
    if (on_ && shown_)
        std::fputs("\r\033[K", stderr);
    shown_ = false;
}

void note(const char* prog, const std::string& msg) {
    if (!quiet())
        std::fprintf(stderr, "%s: %s\n", prog, msg.c_str());
}

}  // namespace zt::tools
