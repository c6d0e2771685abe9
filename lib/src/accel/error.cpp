// zt::DeviceError: the one place that formats "device: operation: strerror".
#include <cstring>
#include <string>

#include <zynqtag/error.hpp>

namespace zt {

namespace {
std::string device_message(const std::string& device, const std::string& op, int err) {
    std::string m = device + ": " + op;
    if (err != 0) {
        m += ": ";
        m += std::strerror(err);
    }
    return m;
}
}  // namespace

DeviceError::DeviceError(const std::string& device, const std::string& op, int err)
    : Error(device_message(device, op, err), err) {}

}  // namespace zt
