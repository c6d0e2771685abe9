#include "apriltag_ref.hpp"

#include <map>

extern "C" {
#include <apriltag/apriltag.h>
}

#include "families.hpp"

namespace zt::testing {

std::vector<RefDetection> apriltag_detect(const Image<uint8_t>& img, const std::string& family,
                                          double quad_decimate) {
    // One detector per family and thread, kept: building the quick-decode table
    // of a large family takes seconds.
    struct Det {
        apriltag_detector_t* td = nullptr;
        ~Det() {
            if (td)
                apriltag_detector_destroy(td);
        }
    };
    thread_local std::map<std::string, Det> cache;
    Det& slot = cache[family];
    if (!slot.td) {
        apriltag_family_t* fam = render::family(family);
        slot.td = apriltag_detector_create();
        // Two correctable bits, as apriltag's default, except for the very large
        // families whose quick-decode table would then take gigabytes.
        apriltag_detector_add_family_bits(slot.td, fam, fam->ncodes > 4000 ? 1 : 2);
    }
    apriltag_detector_t* td = slot.td;
    td->quad_decimate = static_cast<float>(quad_decimate);
    td->quad_sigma = 0;
    td->nthreads = 1;
    td->refine_edges = true;
    image_u8_t im{img.width(), img.height(), static_cast<int32_t>(img.stride()),
                  const_cast<uint8_t*>(img.data())};
    zarray_t* dets = apriltag_detector_detect(td, &im);
    std::vector<RefDetection> out;
    for (int i = 0; i < zarray_size(dets); ++i) {
        apriltag_detection_t* d;
        zarray_get(dets, i, &d);
        RefDetection r;
        r.family = d->family->name;
        r.id = d->id;
        r.hamming = d->hamming;
        r.margin = d->decision_margin;
        for (int k = 0; k < 4; ++k)
            r.corners[k] = {d->p[k][0], d->p[k][1]};
        r.center = {d->c[0], d->c[1]};
        out.push_back(r);
    }
    apriltag_detections_destroy(dets);
    return out;
}

}  // namespace zt::testing
