// The C API (zynqtag/zynqtag.h) over zt::Accelerator. Exceptions stop here:
// each maps to a zt_status and its message goes to the thread's last error.
#include <zynqtag/zynqtag.h>

#include <cstring>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include <zynqtag/accel.hpp>
#include <zynqtag/error.hpp>

#include "c_api.hpp"

struct zt_output {
    zt::Output out;
    zt_accel* owner = nullptr;
    bool in_use = false;
};

struct zt_accel {
    std::unique_ptr<zt::Accelerator> acc;
    std::vector<zt_output> outputs;  // one per slot, so dequeue allocates nothing
};

using zt::capi::fail;
using zt::capi::guard;
using zt::capi::null_arg;
using zt::capi::read_struct;
using zt::capi::write_struct;

extern "C" {

zt_status zt_accel_open(const zt_accel_config* config, zt_accel** accel) {
    if (!config || !accel)
        return null_arg("zt_accel_open");
    *accel = nullptr;
    return guard([&] {
        zt_accel_config full;
        zt_accel_config_init(&full);
        read_struct(config, full, "zt_accel_open", "zt_accel_config");
        const zt_accel_config* c = &full;
        zt::AccelConfig cfg;
        // A C caller may store any int in the enum; loading a value outside
        // the enumerators as zt_backend is undefined in C++, so read the int.
        static_assert(sizeof(zt_backend) == sizeof(int), "zt_backend is an int in C");
        int backend = 0;
        std::memcpy(&backend, &c->backend, sizeof backend);
        switch (backend) {
            case ZT_BACKEND_AUTO:
                cfg.backend = zt::BackendKind::Auto;
                break;
            case ZT_BACKEND_V4L2:
                cfg.backend = zt::BackendKind::V4l2;
                break;
            case ZT_BACKEND_CPU:
                cfg.backend = zt::BackendKind::Cpu;
                break;
            default:
                throw zt::InvalidArgument("zt_accel_open: unknown backend " +
                                          std::to_string(backend));
        }
        if (c->device)
            cfg.device = c->device;
        cfg.width = c->width;
        cfg.height = c->height;
        cfg.in_stride = c->in_stride;
        cfg.sigma_centi = c->sigma_centi;
        cfg.planes = c->planes;
        cfg.in_flight = c->in_flight;
        cfg.timeout_ms = c->timeout_ms;
        auto a = std::make_unique<zt_accel>();
        a->acc = zt::Accelerator::open(cfg);
        a->outputs.resize(static_cast<std::size_t>(cfg.in_flight));
        for (auto& o : a->outputs)
            o.owner = a.get();
        *accel = a.release();
    });
}

void zt_accel_close(zt_accel* a) {
    if (!a)
        return;
    for (auto& o : a->outputs)
        o.out.release();
    delete a;
}

const char* zt_accel_description(const zt_accel* a) {
    return a ? a->acc->description().c_str() : "";
}

zt_backend zt_accel_backend(const zt_accel* a) {
    if (!a)
        return ZT_BACKEND_AUTO;
    return a->acc->kind() == zt::BackendKind::V4l2 ? ZT_BACKEND_V4L2 : ZT_BACKEND_CPU;
}

static zt::GrayView frame_view(const zt_accel* a, const uint8_t* frame, ptrdiff_t stride) {
    const auto& cfg = a->acc->config();
    return zt::GrayView{frame, cfg.width, cfg.height, stride};
}

zt_status zt_accel_process(zt_accel* a, const uint8_t* frame, ptrdiff_t stride,
                           const zt_planes_out* planes_out) {
    if (!a || !frame || !planes_out)
        return null_arg("zt_accel_process");
    return guard([&] {
        zt_planes_out full;
        zt_planes_out_init(&full);
        read_struct(planes_out, full, "zt_accel_process", "zt_planes_out");
        const zt_planes_out* out = &full;
        const auto& cfg = a->acc->config();
        zt::PlanesOut o;
        if (out->blur)
            o.blur = {out->blur, cfg.width, cfg.height, out->blur_stride};
        if (out->mag)
            o.mag = {out->mag, cfg.width, cfg.height, out->mag_stride};
        if (out->theta)
            o.theta = {out->theta, cfg.width, cfg.height, out->theta_stride};
        a->acc->process(frame_view(a, frame, stride), o);
    });
}

zt_status zt_accel_queue(zt_accel* a, const uint8_t* frame, ptrdiff_t stride, uint64_t cookie) {
    if (!a || !frame)
        return null_arg("zt_accel_queue");
    return guard([&] { a->acc->queue(frame_view(a, frame, stride), cookie); });
}

zt_status zt_accel_queue_dmabuf(zt_accel* a, int fd, size_t offset, ptrdiff_t stride,
                                uint64_t cookie) {
    if (!a)
        return null_arg("zt_accel_queue_dmabuf");
    return guard([&] {
        const auto& cfg = a->acc->config();
        a->acc->queue(zt::DmabufFrame{fd, offset, stride, cfg.width, cfg.height}, cookie);
    });
}

zt_status zt_accel_dequeue(zt_accel* a, int timeout_ms, zt_output** out) {
    if (!a || !out)
        return null_arg("zt_accel_dequeue");
    *out = nullptr;
    zt_output* slot = nullptr;
    for (auto& o : a->outputs)
        if (!o.in_use) {
            slot = &o;
            break;
        }
    if (!slot)
        return fail(ZT_ERR_INVALID, "zt_accel_dequeue: every output is held (release one first)",
                    EBUSY);
    bool got = false;
    const zt_status s = guard([&] {
        auto o = a->acc->dequeue(timeout_ms);
        if (o) {
            slot->out = std::move(*o);
            got = true;
        }
    });
    if (s != ZT_OK)
        return s;
    if (!got)
        return fail(ZT_ERR_TIMEOUT, "zt_accel_dequeue: no frame done in time", ETIMEDOUT);
    slot->in_use = true;
    *out = slot;
    return ZT_OK;
}

int zt_accel_poll_fd(const zt_accel* a) {
    return a ? a->acc->poll_fd() : -1;
}

zt_status zt_accel_stats_get(const zt_accel* a, zt_accel_stats* s) {
    if (!a || !s)
        return null_arg("zt_accel_stats_get");
    return guard([&] {
        const zt::AccelStats st = a->acc->stats();
        zt_accel_stats full;
        zt_accel_stats_init(&full);
        full.frames = st.frames;
        full.copied_inputs = st.copied_inputs;
        full.zero_copy_inputs = st.zero_copy_inputs;
        full.import_fallbacks = st.import_fallbacks;
        full.frame_errors = st.frame_errors;
        full.import_cache_misses = st.import_cache_misses;
        write_struct(s, full, "zt_accel_stats_get", "zt_accel_stats");
    });
}

zt_status zt_output_planes(const zt_output* o, zt_planes* p) {
    if (!o || !p || !o->in_use)
        return null_arg("zt_output_planes");
    return guard([&] {
        const zt::PlanesIn& in = o->out.planes();
        const auto& cfg = o->owner->acc->config();
        zt_planes full;
        zt_planes_init(&full);
        full.blur = in.blur.data;
        full.blur_stride = in.blur.stride;
        full.mag = in.mag.data;
        full.mag_stride = in.mag.stride;
        full.theta = in.theta.data;
        full.theta_stride = in.theta.stride;
        full.width = cfg.width;
        full.height = cfg.height;
        write_struct(p, full, "zt_output_planes", "zt_planes");
    });
}

int zt_output_fd(const zt_output* o, unsigned plane) {
    if (!o || !o->in_use)
        return -1;
    if (plane != ZT_PLANE_BLUR && plane != ZT_PLANE_MAG && plane != ZT_PLANE_THETA)
        return -1;
    return o->out.dmabuf_fd(plane);
}

uint64_t zt_output_cookie(const zt_output* o) {
    return o && o->in_use ? o->out.cookie() : 0;
}

void zt_output_release(zt_output* o) {
    if (!o || !o->in_use)
        return;
    o->out.release();
    o->in_use = false;
}

const char* zt_last_error(void) {
    return zt::capi::g_error.c_str();
}
int zt_last_errno(void) {
    return zt::capi::g_errno;
}

const char* zt_status_str(zt_status s) {
    switch (s) {
        case ZT_OK:
            return "ok";
        case ZT_ERR_INVALID:
            return "invalid argument";
        case ZT_ERR_DEVICE:
            return "device error";
        case ZT_ERR_IO:
            return "I/O error";
        case ZT_ERR_TIMEOUT:
            return "timeout";
        case ZT_ERR_NOMEM:
            return "out of memory";
        case ZT_ERR_INTERNAL:
            return "internal error";
    }
    return "unknown status";
}

}  // extern "C"
