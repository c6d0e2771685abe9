// AprilTag detection on zynqtag's pixel planes: steps 3 to 9 of the original
// algorithm (Olson, ICRA 2011) on the magnitude and theta planes that the FPGA
// core or the CPU backend produce (include/zynqtag/pixel.h, docs/detector.md).
//
//   edges     neighbouring pixels with strong, agreeing gradients, weighted by
//             their direction difference, sorted by a counting sort
//   clusters  union-find merges while the direction and magnitude spreads stay
//             within bounds that shrink with the cluster size
//   segments  weighted line fit of each cluster, oriented dark-to-light
//   chains    segments joined end to start through a spatial grid
//   quads     closed chains of four, size and shape checks; each side refined
//             against the image gradient before the corners are intersected
//   decode    image sampled through the homography, black/white threshold
//             model, matched with up to max_hamming corrected bits, 4 rotations
//   reconcile overlapping detections of one id: lower Hamming, then margin
//
// One Detector per thread; many Detectors may run in parallel. Any frame size
// from 16 x 16 up to zt::kCpuMaxSide (cpu_planes.hpp). Memory follows the
// frame: after the first frame of a given size, detect() makes no heap
// allocation unless a frame needs more than twice what the busiest one before
// it needed (DetectorStats::memory_bytes reports what is held).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <zynqtag/export.h>
#include <zynqtag/family.hpp>
#include <zynqtag/image.hpp>

namespace zt {

// User parameters. Defaults are the original detector's (april.tag.TagDetector,
// 2011), translated to the planes' fixed-point scales; docs/detector.md shows
// each translation. "Q9.4 magnitude" = round(sqrt(gx^2+gy^2)) with gx the
// central difference of the Q8.4 blurred image: 16 units = 1 gray level of
// central difference. Angles are binary: 65536 = 2 pi.
struct ZT_EXPORT DetectorParams {
    // Blur sigma of the segmentation planes, in pixels (the original segSigma).
    // Used when the detector computes the planes itself; the FPGA has it as a
    // control. 0..2.
    double sigma = 0.8;

    // Pixels whose Q9.4 magnitude is below this take no part in edges. The
    // original minMag = 0.004 on the squared gradient of a [0,1] image:
    // sqrt(0.004) * 255 * 16 = 258.
    int min_mag = 258;

    // Largest direction difference of an edge, binary angle. Original
    // maxEdgeCost = 30 degrees = 5461.
    int max_edge_cost = 5461;

    // Edge weights are quantized to 0..edge_weight_scale (original WEIGHT_SCALE
    // 100); the counting sort has this many + 1 buckets. 1..1023.
    int edge_weight_scale = 100;

    // Cluster merge bounds: spread(ab) <= min(spread(a), spread(b)) + K / size(ab).
    // theta_thresh: the original thetaThresh is 100 rad (binary 1043038);
    // zynqtag uses 30 rad = 312924: with 100, clusters of tags 15-18 pixels
    // wide merge across the thin white ring and their corners and the quad is
    // lost (tests/detect SmallTags: 26 of 32 found with 100, all with 30, no
    // loss on large tags). mag_thresh: original magThresh = 1200 on the
    // squared [0,1] gradient; in squared Q9.4 units 1200 * (255 * 16)^2 =
    // 19975680000.
    long long theta_thresh = 312924;
    long long mag_thresh = 19975680000LL;

    // Clusters with fewer pixels are not fitted (original minimumSegmentSize 4);
    // fitted segments shorter than min_segment_length pixels are dropped
    // (original minimumLineLength 4).
    int min_cluster_pixels = 4;
    double min_segment_length = 4.0;

    // A child segment must start within this fraction of the parent's length
    // of the parent's end (original 0.5), plus this many pixels (zynqtag: 1,
    // for tags 15 pixels wide whose sides lose a pixel or two at the corners).
    double chain_radius_frac = 0.5;
    double chain_radius_px = 1.0;

    // Quads: every side and diagonal at least this long (original
    // minimumEdgeLength 6) and longest side / shortest side at most
    // max_aspect (original maxQuadAspectRatio 32).
    double min_quad_edge = 6.0;
    double max_aspect = 32.0;

    // Sub-pixel refinement of each side against the image gradient before the
    // corners are intersected (zynqtag; the original used the fitted lines).
    bool refine_edges = true;

    // Bits the decoder may correct (apriltag's bits_corrected), 0..3.
    int max_hamming = 2;

    // ... but per family at most as many as keep the chance that a random
    // pattern decodes at or below this (ncodes * 4 rotations * sum_{i<=h}
    // C(nbits, i) / 2^nbits; never fewer than 0 bits). With 2e-4: tag36h11,
    // tag36h10 and the 41..52-bit families 2, tag25h9 1, tag16h5 and
    // tagCircle21h7 0 (with 2, 1.7 % of random quads decode as tagCircle21h7
    // and 25 % as tag16h5: they report tags in clutter). 1 = apriltag's
    // behaviour (max_hamming for every family).
    double max_false_accept = 2e-4;

    // Sharpening of the sampled bit values before thresholding (apriltag 3's
    // decode_sharpening; 0 = the original plain threshold).
    double decode_sharpening = 0.25;

    // Detections whose decision margin (mean distance of the bits from the
    // threshold, gray levels) is lower are dropped.
    double min_margin = 0.0;

    // Worker threads for the per-pixel stages (1 = none). Results are the same
    // for every value.
    int threads = 1;

    // Segmentation on a smaller frame, as apriltag 3's quad_decimate: with
    // d > 1, detect(gray) averages each d x d block into one pixel and finds
    // the quads there (planes, edges, ..., quads: d^2 times fewer pixels);
    // the corners are then refined and the tags decoded on the full frame.
    // Tags smaller than about 8 d pixels are lost. Frames that would become
    // smaller than 16 x 16 are taken whole. Planes given to detect(gray,
    // planes) are used as they are (decimate does not apply). 1..4.
    int decimate = 1;

    // Keep a picture of each stage's output (debug_image()).
    bool debug = false;
};

struct ZT_EXPORT Detection {
    const char* family = nullptr;  // TagFamily::name, lives as long as the Detector
    int id = -1;
    int hamming = 0;   // bits corrected
    float margin = 0;  // decision margin, gray levels
    double center[2] = {0, 0};
    // apriltag 3's order and convention: counter-clockwise on the image,
    // corners[0] = tag's (-1, 1) (bottom left of an upright tag), pixel (x, y)
    // covers [x, x+1) x [y, y+1).
    double corners[4][2] = {};
    double H[9] = {};  // tag (-1..1) to image, row-major, apriltag 3's
};

// Per-frame statistics, as apriltag 3's timeprofile: one entry per stage.
struct ZT_EXPORT DetectorStats {
    static constexpr int kStages = 10;
    static const char* const kStageNames[kStages];  // "planes", "edges", ...
    double stage_ms[kStages] = {};
    double total_ms = 0;
    int edges = 0;
    int clusters = 0;
    int segments = 0;
    int quads = 0;
    int decoded = 0;
    int children_dropped = 0;  // chain links beyond the cap (16 per segment)
    int quads_dropped = 0;     // quads beyond the size-derived cap
    // Heap memory the detector holds after the frame: its planes (when it
    // made them) and every stage's buffers. Per-pixel buffers follow the
    // frame size, the others the busiest frame so far (docs/detector.md).
    size_t memory_bytes = 0;
};

class ZT_EXPORT Detector {
  public:
    // Families by name, as family_names() lists them.
    explicit Detector(const std::vector<std::string>& families = {"tag36h11"},
                      const DetectorParams& params = {});
    ~Detector();
    Detector(const Detector&) = delete;
    Detector& operator=(const Detector&) = delete;
    Detector(Detector&&) noexcept;
    Detector& operator=(Detector&&) noexcept;

    // Computes the planes with the CPU backend (params.sigma), then detects.
    const std::vector<Detection>& detect(const GrayView& gray);

    // Detects on planes made elsewhere (the FPGA). gray is the frame the planes
    // were made from, used for decoding and refinement; if it is empty, the
    // blurred plane is used instead. mag and theta must be present.
    const std::vector<Detection>& detect(const GrayView& gray, const PlanesIn& planes);

    const DetectorParams& params() const;
    const std::vector<TagFamily>& families() const;
    const DetectorStats& stats() const;  // of the last frame

    // With params.debug: a picture of a stage's output of the last frame
    // ("edges", "clusters", "segments", "quads"), 8-bit gray, or empty.
    GrayView debug_image(const std::string& stage) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace zt
