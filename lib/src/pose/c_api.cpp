// The pose C API (zynqtag/zynqtag.h) over zt::estimate_tag_pose and
// zt::estimate_bundle_pose.
#include <zynqtag/zynqtag.h>

#include <cerrno>
#include <memory>
#include <string>
#include <vector>

#include <zynqtag/pose.hpp>

#include "c_api.hpp"

using zt::capi::fail;
using zt::capi::guard;
using zt::capi::null_arg;
using zt::capi::read_struct;
using zt::capi::write_struct;

struct zt_bundle {
    zt::Bundle b;
    // reused: only grows, its family strings assigned in place (no allocation
    // once as many detections as ever and the longest family name were seen)
    mutable std::vector<zt::BundleObservation> seen;
};

namespace {

zt::CameraModel camera_of(const zt_camera* in, const char* fn) {
    zt_camera c;
    zt_camera_init(&c);
    read_struct(in, c, fn, "zt_camera");
    zt::CameraModel m;
    m.fx = c.fx;
    m.fy = c.fy;
    m.cx = c.cx;
    m.cy = c.cy;
    m.dist.k1 = c.k1;  // the C API's camera is radial-tangential
    m.dist.k2 = c.k2;
    m.dist.p1 = c.p1;
    m.dist.p2 = c.p2;
    m.dist.k3 = c.k3;
    m.width = c.width;
    m.height = c.height;
    m.validate();
    return m;
}

void put(const zt::PoseResult& r, zt_pose* out, const char* fn) {
    zt_pose p;
    zt_pose_init(&p);
    std::memcpy(p.R, r.best.pose.R.data(), sizeof p.R);
    std::memcpy(p.t, r.best.pose.t.data(), sizeof p.t);
    p.error = r.best.error;
    p.alt_valid = r.alt.valid ? 1 : 0;
    if (r.alt.valid) {
        std::memcpy(p.alt_R, r.alt.pose.R.data(), sizeof p.alt_R);
        std::memcpy(p.alt_t, r.alt.pose.t.data(), sizeof p.alt_t);
        p.alt_error = r.alt.error;
    }
    std::memcpy(p.covariance, r.covariance.data(), sizeof p.covariance);
    write_struct(out, p, fn, "zt_pose");
}

std::array<zt::Vec2, 4> corners_of(const zt_detection* d) {
    std::array<zt::Vec2, 4> c;
    for (int k = 0; k < 4; ++k)
        c[static_cast<std::size_t>(k)] = {d->corners[k][0], d->corners[k][1]};
    return c;
}

}  // namespace

extern "C" {

zt_status zt_pose_estimate(const zt_camera* camera, const zt_detection* det, double tag_size,
                           zt_pose* pose) {
    if (!camera || !det || !pose)
        return null_arg("zt_pose_estimate");
    const char* why = nullptr;
    bool posed = true;
    const zt_status s = guard([&] {
        const zt::CameraModel cam = camera_of(camera, "zt_pose_estimate");
        zt::PoseResult r;
        posed = zt::try_estimate_tag_pose(corners_of(det), tag_size, cam, {}, r, &why);
        if (posed)
            put(r, pose, "zt_pose_estimate");
    });
    // no pose for these corners: an error without an exception (nothing allocated)
    return s == ZT_OK && !posed ? fail(ZT_ERR_INVALID, why, EINVAL) : s;
}

zt_status zt_bundle_load(const char* path, zt_bundle** bundle) {
    if (!path || !bundle)
        return null_arg("zt_bundle_load");
    *bundle = nullptr;
    return guard([&] {
        auto b = std::make_unique<zt_bundle>();
        b->b = zt::read_bundle(path);
        *bundle = b.release();
    });
}

zt_status zt_bundle_parse(const char* text, zt_bundle** bundle) {
    if (!text || !bundle)
        return null_arg("zt_bundle_parse");
    *bundle = nullptr;
    return guard([&] {
        auto b = std::make_unique<zt_bundle>();
        b->b = zt::parse_bundle(text, "bundle");
        *bundle = b.release();
    });
}

void zt_bundle_destroy(zt_bundle* b) {
    delete b;
}

zt_status zt_pose_estimate_bundle(const zt_camera* camera, const zt_bundle* bundle,
                                  const zt_detection* const* dets, int n, zt_pose* pose,
                                  int* tags_used) {
    if (tags_used)
        *tags_used = 0;
    if (!camera || !bundle || (!dets && n > 0) || !pose)
        return null_arg("zt_pose_estimate_bundle");
    const char* why = nullptr;
    bool posed = true;
    const zt_status s = guard([&] {
        const zt::CameraModel cam = camera_of(camera, "zt_pose_estimate_bundle");
        auto& seen = bundle->seen;
        const std::size_t count = n > 0 ? static_cast<std::size_t>(n) : 0;
        if (seen.size() < count)
            seen.resize(count);
        for (std::size_t i = 0; i < count; ++i) {
            const zt_detection* d = dets[i];
            if (!d || !d->family)
                throw zt::InvalidArgument("zt_pose_estimate_bundle: detection " +
                                          std::to_string(i) + " is NULL");
            zt::BundleObservation& o = seen[i];
            o.family.assign(d->family);
            o.id = d->id;
            o.corners = corners_of(d);
        }
        int used = 0;
        zt::PoseResult r;
        posed =
            zt::try_estimate_bundle_pose(bundle->b, seen.data(), count, cam, {}, r, &used, &why);
        if (posed) {
            put(r, pose, "zt_pose_estimate_bundle");
            if (tags_used)
                *tags_used = used;
        }
    });
    return s == ZT_OK && !posed ? fail(ZT_ERR_INVALID, why, EINVAL) : s;
}

}  // extern "C"
