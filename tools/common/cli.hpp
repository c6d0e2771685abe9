// The command-line conventions every zynqtag program follows, on Debian's CLI11
// (libcli11-dev), so that each program reads like the others and like the
// tools people know (docs/cli.md):
//   --help / -h      usage of the program, or of one mode (zynqtag-bench MODE --help),
//                    printed without doing any work; exit 0
//   --version        "zynqtag-detect 0.1.0" (the project version); exit 0
//   --quiet / -q     no progress and no notes on stderr; errors are still printed
//   exit status      0 ok, 1 the run failed (an input could not be read, a target missed),
//                    2 usage (unknown option, bad value, missing argument)
//   errors           "PROG: --OPTION: expected a number in 1..64, got '100'"
//   numbers          printed as people type them: 0.8, 64, 1e-05 (never 1.000000)
#pragma once

#include <CLI/CLI.hpp>

#include <zynqtag/camera.hpp>

#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace zt::tools {

// The project version (CMake's PROJECT_VERSION).
const char* version();

// v the shortest way that reads back as the same double, as people type it:
// 0.8, 64, -3.25, 1e-05. NaN and infinities are "nan", "inf", "-inf".
std::string format_number(double v);

// True after --quiet.
bool quiet();
void set_quiet(bool q);

// A usage error found after parsing (a combination of options, an input
// that cannot be a pixel size...): printed as "PROG: message", exit 2.
struct UsageError : CLI::ParseError {
    explicit UsageError(const std::string& msg) : CLI::ParseError(msg, 2) {}
};

// A CLI11 validator for numbers in [lo, hi]: the message names the range as
// people write it, "expected a number in 0..2, got '5'" (CLI11 prefixes the
// option's name). integer: the value must also be a whole number.
CLI::Validator range(double lo, double hi, bool integer = false);
// A validator for numbers > lo (open at lo, no upper bound): "expected a number > 0, got '-1'".
CLI::Validator above(double lo);
// A validator for one of `choices`: "expected one of optimized, reference, got 'fast'".
CLI::Validator one_of(const std::vector<std::string>& choices);
// A validator for a frame size "WxH" within the CPU path's limits (zt::parse_frame_size).
CLI::Validator frame_size();

// The application object of one program, with the common flags added
// (--version, --quiet) and CLI11's help formatter tuned to familiar tools.
std::unique_ptr<CLI::App> make_app(const std::string& name, const std::string& description);
// The same conventions on a mode of a program (zynqtag-bench MODE).
CLI::App* add_mode(CLI::App& app, const std::string& name, const std::string& description);

// Parses argv into `app` and runs `body` (which returns the exit status).
// Help and version print to stdout and give 0; a usage error prints
// "PROG: message" and "Try 'PROG --help' for more information." to stderr and
// gives 2; an exception out of `body` prints "PROG: what" and gives 1
// (UsageError out of body: 2).
int run(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

// A calibration states the image size it was made for; its numbers are wrong
// for any other (docs/cli.md). Throws zt::IoError naming `source` (the file,
// or --camera) when `cam` has a size and the frame is not of it.
void check_calibration_size(const CameraModel& cam, const std::string& source, int width,
                            int height);

// A progress line on stderr ("clip.avi: [####    ] 42% 17/40"), written only when
// stderr is a terminal and --quiet is off; cleared by done().
class Progress {
  public:
    explicit Progress(std::string label);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;
    void update(long done, long total);  // total <= 0: unknown
    void done();

  private:
    std::string label_;
    bool on_;
    bool shown_ = false;
};

// A note for people on stderr ("PROG: ..."), dropped with --quiet.
void note(const char* prog, const std::string& msg);

}  // namespace zt::tools
