#include "mavlink.hpp"

#include <array>
#include <cstddef>
#include <cstring>

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the encoder copies fields as they are in memory: MAVLink is little-endian");

namespace zt::mavlink {
namespace {

// One field as the XML declares it, and where its value sits in our struct.
struct Field {
    const char* type;  // XML type of one element ("uint8_t_mavlink_version" is "uint8_t")
    const char* name;
    uint8_t array;  // array length, 0 for a scalar
    bool extension;
    std::size_t offset;  // in the value struct
};

std::size_t type_size(const char* t) {
    if (std::strcmp(t, "uint64_t") == 0 || std::strcmp(t, "int64_t") == 0 ||
        std::strcmp(t, "double") == 0)
        return 8;
    if (std::strcmp(t, "uint32_t") == 0 || std::strcmp(t, "int32_t") == 0 ||
        std::strcmp(t, "float") == 0)
        return 4;
    if (std::strcmp(t, "uint16_t") == 0 || std::strcmp(t, "int16_t") == 0)
        return 2;
    return 1;
}

constexpr int kMaxFields = 16;

// A message: its fields in XML order, and what follows from them.
struct Message {
    const char* name;
    uint32_t id;
    int count;
    Field xml[kMaxFields];
    // derived
    int order[kMaxFields];                // wire order (indices into xml)
    std::size_t wire_offset[kMaxFields];  // of xml[i] in the payload
    std::size_t length = 0;
    uint8_t crc_extra = 0;
};

void crc_str(const char* s, uint16_t& crc) {
    for (; *s; ++s)
        crc = crc_accumulate(static_cast<uint8_t>(*s), crc);
}

void derive(Message& m) {
    // base fields by element size, largest first, stable; extensions after, as declared
    int n = 0;
    for (std::size_t sz : {8, 4, 2, 1})
        for (int i = 0; i < m.count; ++i)
            if (!m.xml[i].extension && type_size(m.xml[i].type) == sz)
                m.order[n++] = i;
    for (int i = 0; i < m.count; ++i)
        if (m.xml[i].extension)
            m.order[n++] = i;
    std::size_t off = 0;
    uint16_t crc = 0xFFFF;
    crc_str(m.name, crc);
    crc_str(" ", crc);
    for (int k = 0; k < n; ++k) {
        const Field& f = m.xml[m.order[k]];
        m.wire_offset[m.order[k]] = off;
        off += type_size(f.type) * (f.array ? f.array : 1);
        if (f.extension)
            continue;
        crc_str(f.type, crc);
        crc_str(" ", crc);
        crc_str(f.name, crc);
        crc_str(" ", crc);
        if (f.array)
            crc = crc_accumulate(f.array, crc);
    }
    m.length = off;
    m.crc_extra = static_cast<uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

#define ZT_F(S, type, name, arr, ext)            \
    Field {                                      \
        type, #name, arr, ext, offsetof(S, name) \
    }

const Message& heartbeat() {
    static const Message m = [] {
        using S = Heartbeat;
        Message r{
            "HEARTBEAT",
            kHeartbeatId,
            6,
            {ZT_F(S, "uint8_t", type, 0, false), ZT_F(S, "uint8_t", autopilot, 0, false),
             ZT_F(S, "uint8_t", base_mode, 0, false), ZT_F(S, "uint32_t", custom_mode, 0, false),
             ZT_F(S, "uint8_t", system_status, 0, false),
             ZT_F(S, "uint8_t", mavlink_version, 0, false)},
            {},
            {}};
        derive(r);
        return r;
    }();
    return m;
}

const Message& landing_target() {
    static const Message m = [] {
        using S = LandingTarget;
        Message r{
            "LANDING_TARGET",
            kLandingTargetId,
            14,
            {ZT_F(S, "uint64_t", time_usec, 0, false), ZT_F(S, "uint8_t", target_num, 0, false),
             ZT_F(S, "uint8_t", frame, 0, false), ZT_F(S, "float", angle_x, 0, false),
             ZT_F(S, "float", angle_y, 0, false), ZT_F(S, "float", distance, 0, false),
             ZT_F(S, "float", size_x, 0, false), ZT_F(S, "float", size_y, 0, false),
             ZT_F(S, "float", x, 0, true), ZT_F(S, "float", y, 0, true),
             ZT_F(S, "float", z, 0, true), ZT_F(S, "float", q, 4, true),
             ZT_F(S, "uint8_t", type, 0, true), ZT_F(S, "uint8_t", position_valid, 0, true)},
            {},
            {}};
        derive(r);
        return r;
    }();
    return m;
}

const Message& vision_position_estimate() {
    static const Message m = [] {
        using S = VisionPositionEstimate;
        Message r{"VISION_POSITION_ESTIMATE",
                  kVisionPositionEstimateId,
                  9,
                  {ZT_F(S, "uint64_t", usec, 0, false), ZT_F(S, "float", x, 0, false),
                   ZT_F(S, "float", y, 0, false), ZT_F(S, "float", z, 0, false),
                   ZT_F(S, "float", roll, 0, false), ZT_F(S, "float", pitch, 0, false),
                   ZT_F(S, "float", yaw, 0, false), ZT_F(S, "float", covariance, 21, true),
                   ZT_F(S, "uint8_t", reset_counter, 0, true)},
                  {},
                  {}};
        derive(r);
        return r;
    }();
    return m;
}

#undef ZT_F

const Message* find(uint32_t id) {
    switch (id) {
        case kHeartbeatId:
            return &heartbeat();
        case kLandingTargetId:
            return &landing_target();
        case kVisionPositionEstimateId:
            return &vision_position_estimate();
        default:
            return nullptr;
    }
}

// The payload of a value struct, in wire order; returns its full length.
std::size_t pack(const Message& m, const void* value, uint8_t* payload) {
    const auto* v = static_cast<const uint8_t*>(value);
    for (int i = 0; i < m.count; ++i) {
        const Field& f = m.xml[i];
        std::memcpy(payload + m.wire_offset[i], v + f.offset,
                    type_size(f.type) * (f.array ? f.array : 1));
    }
    return m.length;
}

}  // namespace

uint16_t crc_accumulate(uint8_t b, uint16_t crc) {
    uint8_t tmp = static_cast<uint8_t>(b ^ (crc & 0xFF));
    tmp = static_cast<uint8_t>(tmp ^ (tmp << 4));
    return static_cast<uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
}

uint16_t crc_calculate(const uint8_t* p, std::size_t n, uint16_t crc) {
    for (std::size_t i = 0; i < n; ++i)
        crc = crc_accumulate(p[i], crc);
    return crc;
}

uint8_t crc_extra(uint32_t msgid) {
    const Message* m = find(msgid);
    return m ? m->crc_extra : 0;
}

std::size_t payload_length(uint32_t msgid) {
    const Message* m = find(msgid);
    return m ? m->length : 0;
}

std::size_t Encoder::frame(uint32_t msgid, const uint8_t* payload, std::size_t len, uint8_t* out) {
    // MAVLink 2: trailing zero bytes of the payload are not sent (at least one byte is)
    while (len > 1 && payload[len - 1] == 0)
        --len;
    out[0] = 0xFD;
    out[1] = static_cast<uint8_t>(len);
    out[2] = 0;  // incompat_flags: unsigned
    out[3] = 0;  // compat_flags
    out[4] = seq_++;
    out[5] = sysid_;
    out[6] = compid_;
    out[7] = static_cast<uint8_t>(msgid & 0xFF);
    out[8] = static_cast<uint8_t>((msgid >> 8) & 0xFF);
    out[9] = static_cast<uint8_t>((msgid >> 16) & 0xFF);
    std::memcpy(out + 10, payload, len);
    uint16_t crc = crc_calculate(out + 1, 9 + len);
    crc = crc_accumulate(crc_extra(msgid), crc);
    out[10 + len] = static_cast<uint8_t>(crc & 0xFF);
    out[11 + len] = static_cast<uint8_t>(crc >> 8);
    return 12 + len;
}

std::size_t Encoder::encode(const Heartbeat& v, uint8_t* out) {
    uint8_t p[255] = {};
    const std::size_t n = pack(heartbeat(), &v, p);
    return frame(kHeartbeatId, p, n, out);
}

std::size_t Encoder::encode(const LandingTarget& v, uint8_t* out) {
    uint8_t p[255] = {};
    const std::size_t n = pack(landing_target(), &v, p);
    return frame(kLandingTargetId, p, n, out);
}

std::size_t Encoder::encode(const VisionPositionEstimate& v, uint8_t* out) {
    uint8_t p[255] = {};
    const std::size_t n = pack(vision_position_estimate(), &v, p);
    return frame(kVisionPositionEstimateId, p, n, out);
}

}  // namespace zt::mavlink
