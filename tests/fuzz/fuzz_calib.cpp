// libFuzzer target: OpenCV FileStorage calibration text (YAML or XML) through
// zt::parse_opencv_calibration. A bad file must end in zt::InvalidArgument;
// a file it accepts must give a camera model that validates. Anything else
// (a crash, a sanitizer report, another exception) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <zynqtag/camera.hpp>
#include <zynqtag/error.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const zt::CameraModel cam = zt::parse_opencv_calibration(text, "fuzz.yaml");
        cam.validate();
        if (cam.width < 0 || cam.height < 0)
            std::abort();
    } catch (const zt::InvalidArgument&) {
    }
    return 0;
}
