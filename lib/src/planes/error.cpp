// Messages of the library's exceptions (lib/include/zynqtag/error.hpp).
#include <zynqtag/error.hpp>

#include <cstring>

namespace zt {

DeviceError::DeviceError(const std::string& device, const std::string& op, int err)
    : Error(device + ": " + op + ": " + std::strerror(err), err) {}

}  // namespace zt
