// A MAVLink 2 encoder for the three messages zynqtag-track sends: HEARTBEAT
// (0), VISION_POSITION_ESTIMATE (102) and LANDING_TARGET (149), unsigned.
//
// Each message is described once, by its fields as the MAVLink XML lists them
// (common.xml / minimal.xml): type, name, array length, extension or not. From
// that description come
//   - the wire order: the base fields sorted by the size of their element type,
//     largest first, stable; the extension fields after them in XML order;
//   - CRC_EXTRA: the X.25 CRC of "NAME " and, per base field in wire order,
//     "type name " (and the array length as one byte), folded to 8 bits,
//     as mavgen computes it.
// The encoder writes the frame (STX 0xFD, len, incompat 0, compat 0, seq,
// sysid, compid, msgid 24-bit, payload, CRC) with the payload's trailing zero
// bytes truncated (never below one byte), as MAVLink 2 requires. Nothing
// allocates: frames are written into a caller's fixed buffer.
#pragma once

#include <cstddef>
#include <cstdint>

namespace zt::mavlink {

constexpr std::size_t kMaxFrame = 10 + 255 + 2;  // header, payload, CRC (unsigned)

// The values, in the XML's field names and units.
struct Heartbeat {
    uint8_t type = 18;      // MAV_TYPE_ONBOARD_CONTROLLER
    uint8_t autopilot = 8;  // MAV_AUTOPILOT_INVALID: not an autopilot
    uint8_t base_mode = 0;
    uint32_t custom_mode = 0;
    uint8_t system_status = 4;  // MAV_STATE_ACTIVE
    uint8_t mavlink_version = 3;
};

struct LandingTarget {
    uint64_t time_usec = 0;
    uint8_t target_num = 0;
    uint8_t frame = 12;              // MAV_FRAME_BODY_FRD
    float angle_x = 0, angle_y = 0;  // rad
    float distance = 0;              // m
    float size_x = 0, size_y = 0;    // rad
    // extensions
    float x = 0, y = 0, z = 0;  // m, in `frame`
    float q[4] = {1, 0, 0, 0};  // w, x, y, z
    uint8_t type = 3;           // LANDING_TARGET_TYPE_VISION_FIDUCIAL
    uint8_t position_valid = 0;
};

struct VisionPositionEstimate {
    uint64_t usec = 0;
    float x = 0, y = 0, z = 0;           // m, local NED
    float roll = 0, pitch = 0, yaw = 0;  // rad
    float covariance[21] = {};           // upper triangle, row-major, of (x y z roll pitch yaw)
    uint8_t reset_counter = 0;
};

constexpr uint32_t kHeartbeatId = 0;
constexpr uint32_t kVisionPositionEstimateId = 102;
constexpr uint32_t kLandingTargetId = 149;

// CRC_EXTRA of each message, computed from its field description.
uint8_t crc_extra(uint32_t msgid);
// Payload length before truncation (base + extensions).
std::size_t payload_length(uint32_t msgid);

// X.25 / CRC-16/MCRF4XX as MAVLink uses it (init 0xFFFF).
uint16_t crc_accumulate(uint8_t b, uint16_t crc);
uint16_t crc_calculate(const uint8_t* p, std::size_t n, uint16_t crc = 0xFFFF);

// Frames messages from one system / component, with its sequence counter
// (one per link, incremented per frame, wrapping at 256).
class Encoder {
  public:
    Encoder(uint8_t sysid, uint8_t compid) : sysid_(sysid), compid_(compid) {}
    // Each writes one frame into out (kMaxFrame bytes) and returns its length.
    std::size_t encode(const Heartbeat& m, uint8_t* out);
    std::size_t encode(const LandingTarget& m, uint8_t* out);
    std::size_t encode(const VisionPositionEstimate& m, uint8_t* out);
    uint8_t next_sequence() const { return seq_; }
    uint8_t sysid() const { return sysid_; }
    uint8_t compid() const { return compid_; }

  private:
    std::size_t frame(uint32_t msgid, const uint8_t* payload, std::size_t len, uint8_t* out);
    uint8_t sysid_, compid_;
    uint8_t seq_ = 0;
};

}  // namespace zt::mavlink
