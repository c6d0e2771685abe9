// After the first frame of a given size, detection allocates nothing: every
// malloc family call in the process is counted (tests/common/count_malloc.hpp:
// glibc's allocator functions interposed and forwarded to __libc_*), so
// operator new, std::vector and anything libzynqtag calls are all seen. Also:
// size changes.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <cstring>

#include <zynqtag/cpu_planes.hpp>
#include <zynqtag/detector.hpp>

#include "scene.hpp"
// after every system header (it defines malloc and friends)
#include "../common/count_malloc.hpp"

namespace {

zt::GrayView view(const cv::Mat& m) {
    return {m.data, m.cols, m.rows, static_cast<std::ptrdiff_t>(m.step)};
}

cv::Mat scene(int w, int h, unsigned seed, int ntags) {
    zt_test::SceneOptions o;
    o.width = w;
    o.height = h;
    o.seed = seed;
    o.background = -1;
    o.supersample = 4;
    std::vector<zt_test::TagPlacement> tags;
    for (int i = 0; i < ntags; i++) {
        zt_test::TagPlacement t;
        t.id = static_cast<int>(seed * 13 + i * 7) % 587;
        t.corners = zt_test::place(w * (0.25 + 0.5 * (i % 2)), h * (0.3 + 0.4 * (i / 2)),
                                   std::min(w, h) / 4.0, 0.3 * i + 0.1 * seed);
        tags.push_back(t);
    }
    return zt_test::render(tags, o);
}

long allocs_during(zt::Detector& det, const cv::Mat& img, size_t* found) {
    g_allocs = 0;
    g_counting = true;
    const auto& d = det.detect(view(img));
    g_counting = false;
    *found = d.size();
    return g_allocs.load();
}

}  // namespace

TEST(DetectAlloc, CounterSeesAllocations) {
    g_allocs = 0;
    g_counting = true;
    void* volatile p = std::malloc(64);
    int* volatile q = new int[4];
    g_counting = false;
    std::free(p);
    delete[] q;
    EXPECT_GE(g_allocs.load(), 2);
}

TEST(DetectAlloc, NoAllocationAfterFirstFrameOfASize) {
    for (int threads : {1, 2, 3}) {  // 3: one thread, decimate 2
        zt::DetectorParams p;
        p.threads = threads == 3 ? 1 : threads;
        p.decimate = threads == 3 ? 2 : 1;
        zt::Detector det({"tag36h11", "tag25h9"}, p);
        const cv::Mat a = scene(640, 480, 1, 4), b = scene(640, 480, 2, 3),
                      c = scene(640, 480, 3, 0);
        size_t n = 0;
        det.detect(view(a));  // first frame of the size: allocations allowed
        EXPECT_EQ(allocs_during(det, a, &n), 0) << "threads " << threads;
        EXPECT_EQ(n, 4u);
        EXPECT_EQ(allocs_during(det, b, &n), 0) << "threads " << threads;
        EXPECT_EQ(n, 3u);
        EXPECT_EQ(allocs_during(det, c, &n), 0) << "threads " << threads;
        EXPECT_EQ(n, 0u);
    }
}

// apriltag PR #434: allocation-free reuse crashed on a resolution change.
TEST(DetectAlloc, SizeChangesKeepWorking) {
    zt::Detector det({"tag36h11"});
    const int sizes[][2] = {{640, 480}, {320, 240}, {800, 600}, {17, 2048},
                            {3000, 40}, {640, 480}, {1024, 64}, {320, 240}};
    for (const auto& s : sizes) {
        const int nt = s[0] >= 200 && s[1] >= 200 ? 4 : 0;
        const cv::Mat img = scene(s[0], s[1], static_cast<unsigned>(s[0] + s[1]), nt);
        size_t n = 0;
        det.detect(view(img));
        EXPECT_EQ(allocs_during(det, img, &n), 0) << s[0] << "x" << s[1];
        EXPECT_EQ(n, static_cast<size_t>(nt)) << s[0] << "x" << s[1];
    }
}

// The FPGA path: planes made elsewhere, detection only.
TEST(DetectAlloc, NoAllocationOnPrecomputedPlanes) {
    for (int threads : {1, 2}) {
        zt::DetectorParams p;
        p.threads = threads;
        zt::Detector det({"tag36h11"}, p);
        const cv::Mat a = scene(640, 480, 4, 4), b = scene(640, 480, 5, 2);
        zt::PlaneSet pa, pb;
        pa.resize(640, 480);
        pb.resize(640, 480);
        zt::CpuPlanes cpu;
        cpu.compute(view(a), zt::blur_coefs_for_sigma(0.8), pa.out());
        cpu.compute(view(b), zt::blur_coefs_for_sigma(0.8), pb.out());
        det.detect(view(a), pa.in());
        for (int rep = 0; rep < 2; rep++) {
            g_allocs = 0;
            g_counting = true;
            const size_t na = det.detect(view(a), pa.in()).size();
            const size_t nb =
                det.detect(zt::GrayView{}, pb.in()).size();  // decode from the blurred plane
            g_counting = false;
            EXPECT_EQ(g_allocs.load(), 0) << "threads " << threads;
            EXPECT_EQ(na, 4u);
            EXPECT_EQ(nb, 2u);
        }
    }
}
