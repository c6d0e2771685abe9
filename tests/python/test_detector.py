"""zynqtag.Detector on scenes rendered by zynqtag-render: the tags of the ground
truth, the same results for every memory layout of the image, the parameters
and their ranges, refused input, and detection running beside other Python
threads (the GIL released)."""
import math
import threading
import unittest

import numpy as np

import common
import zynqtag

# Tags at known places: ids, sizes (m), centres in the camera frame, rotations.
SCENE = ["--tag", "tag36h11,3,0.16,-0.12,-0.02,1.0,0,0,10",
         "--tag", "tag36h11,7,0.1,0.22,0.1,1.2,20,10,0",
         "--tag", "tag36h11,12,0.08,0.05,-0.18,0.9,-25,0,40",
         "--clutter", "20", "--noise", "2"]


def by_id(dets):
    return {d.id: d for d in dets}


class RenderedScene(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.img, cls.truth = common.render("detector-scene", *SCENE)

    def test_finds_the_rendered_tags_where_they_are(self):
        dets = zynqtag.Detector(["tag36h11"]).detect(self.img)
        found = by_id(dets)
        self.assertEqual(sorted(found), sorted(t["id"] for t in self.truth["tags"]))
        for t in self.truth["tags"]:
            d = found[t["id"]]
            self.assertEqual(d.family, "tag36h11")
            self.assertEqual(d.hamming, 0)
            self.assertGreater(d.margin, 50)
            self.assertEqual(d.corners.shape, (4, 2))
            self.assertEqual(d.corners.dtype, np.float64)
            self.assertEqual(d.center.shape, (2,))
            self.assertEqual(d.homography.shape, (3, 3))
            # corners in the C++ API's (apriltag 3's) order and convention,
            # as the ground truth gives them
            err = np.abs(d.corners - np.array(t["corners"])).max()
            self.assertLess(err, 0.15, "tag %d: corners %s, truth %s" % (t["id"], d.corners,
                                                                          t["corners"]))
            # the homography maps the tag's (-1, 1) corner to corners[0]
            p = d.homography @ np.array([-1.0, 1.0, 1.0])
            np.testing.assert_allclose(p[:2] / p[2], d.corners[0], atol=1e-6)
            self.assertIsNone(d.pose)
            self.assertIn("id=%d" % t["id"], repr(d))

    def test_same_as_zynqtag_detect(self):
        """The program and the module run the same library on the same pixels."""
        import json
        path = common.out_dir("scenes") + "/detector-scene.pgm"
        rec = json.loads(common.run(common.program("zynqtag-detect"), "--json", path))
        dets = by_id(zynqtag.Detector().detect(self.img))
        self.assertEqual(sorted(dets), sorted(d["id"] for d in rec["detections"]))
        for c in rec["detections"]:
            d = dets[c["id"]]
            self.assertEqual(d.hamming, c["hamming"])
            self.assertAlmostEqual(d.margin, c["margin"], delta=1e-3)
            # the program prints corners to 1e-3 px (7 significant digits)
            np.testing.assert_allclose(d.corners, c["corners"], atol=1e-3)

    def test_every_memory_layout_gives_the_same_result(self):
        ref = [(d.id, d.corners.tolist()) for d in zynqtag.Detector().detect(self.img)]
        h, w = self.img.shape
        big = np.zeros((h + 20, w + 40), np.uint8)
        big[10:10 + h, 30:30 + w] = self.img
        layouts = {
            "crop of a larger array (a view, rows apart)": big[10:10 + h, 30:30 + w],
            "Fortran order (a copy)": np.asfortranarray(self.img),
            "every other column of a wider array (a copy)":
                np.repeat(self.img, 2, axis=1)[:, ::2],
            "read-only": self.img.copy(),
        }
        layouts["read-only"].setflags(write=False)
        self.assertFalse(layouts["crop of a larger array (a view, rows apart)"].flags.c_contiguous)
        for name, a in layouts.items():
            with self.subTest(layout=name):
                got = [(d.id, d.corners.tolist()) for d in zynqtag.Detector().detect(a)]
                self.assertEqual(got, ref)

    def test_reused_detector_and_other_sizes(self):
        det = zynqtag.Detector()
        first = [d.id for d in det.detect(self.img)]
        small = np.ascontiguousarray(self.img[:240, :320])
        det.detect(small)
        self.assertEqual([d.id for d in det.detect(self.img)], first)
        self.assertGreater(det.stats["total_ms"], 0)
        self.assertIn("decode", det.stats["stage_ms"])

    def test_debug_image(self):
        det = zynqtag.Detector(debug=True)
        det.detect(self.img)
        q = det.debug_image("quads")
        self.assertEqual(q.dtype, np.uint8)
        self.assertEqual(q.ndim, 2)
        self.assertIsNone(zynqtag.Detector().debug_image("quads"))

    def test_families(self):
        self.assertEqual(zynqtag.family_names()[0], "tag36h11")
        self.assertEqual(zynqtag.Detector("tag16h5").families, ["tag16h5"])
        self.assertEqual(zynqtag.Detector().families, ["tag36h11"])
        det = zynqtag.Detector(["tag36h11", "tag25h9"])
        self.assertEqual(det.families, ["tag36h11", "tag25h9"])
        self.assertEqual(sorted(d.id for d in det.detect(self.img)), [3, 7, 12])


class Parameters(unittest.TestCase):
    def test_defaults_are_the_librarys(self):
        p = zynqtag.Detector().params
        self.assertEqual(p["sigma"], 0.8)
        self.assertEqual(p["min_mag"], 258)
        self.assertEqual(p["max_hamming"], 2)
        self.assertEqual(p["theta_thresh"], 312924)
        self.assertEqual(p["mag_thresh"], 19975680000)
        self.assertEqual(p["threads"], 1)
        self.assertIs(p["refine_edges"], True)
        self.assertEqual(set(p), set(zynqtag.Detector.ranges))

    def test_values_are_kept(self):
        det = zynqtag.Detector(sigma=1.5, threads=2, decimate=2, max_hamming=1,
                               refine_edges=False, mag_thresh=10**11, min_margin=-3,
                               max_edge_cost=np.int64(4000))
        p = det.params
        self.assertEqual((p["sigma"], p["threads"], p["decimate"], p["max_hamming"]),
                         (1.5, 2, 2, 1))
        self.assertIs(p["refine_edges"], False)
        self.assertEqual(p["mag_thresh"], 10**11)
        self.assertEqual(p["max_edge_cost"], 4000)

    def test_ranges_hold_at_their_ends(self):
        """Both ends of every range are accepted (by the library as well: a
        range wider than the library's would fail here), one step beyond is a
        ValueError naming the parameter and its range."""
        for name, (lo, hi) in zynqtag.Detector.ranges.items():
            with self.subTest(param=name):
                if isinstance(lo, bool):
                    zynqtag.Detector(**{name: lo})
                    zynqtag.Detector(**{name: hi})
                    with self.assertRaisesRegex(TypeError, name):
                        zynqtag.Detector(**{name: 1})
                    continue
                is_int = isinstance(zynqtag.Detector().params[name], int)
                step = 1 if is_int else 1e-9
                for v in (lo, hi):
                    if math.isfinite(v) and abs(v) < 2**62:
                        zynqtag.Detector(**{name: v})
                for v in (lo - step, hi + step):
                    if not math.isfinite(v) or abs(v) >= 2**62:
                        continue
                    with self.assertRaises(ValueError) as cm:
                        zynqtag.Detector(**{name: v})
                    msg = str(cm.exception)
                    self.assertIn(name, msg)
                    self.assertIn("allowed", msg)

    def test_messages(self):
        with self.assertRaisesRegex(ValueError, r"threads=0 is out of range: allowed 1\.\.64"):
            zynqtag.Detector(threads=0)
        with self.assertRaisesRegex(ValueError, r"sigma=2\.5 is out of range: allowed 0\.\.2"):
            zynqtag.Detector(sigma=2.5)
        with self.assertRaisesRegex(ValueError, r"sigma=nan"):
            zynqtag.Detector(sigma=float("nan"))
        with self.assertRaisesRegex(ValueError, r"max_aspect=0\.5 .*allowed >= 1"):
            zynqtag.Detector(max_aspect=0.5)
        with self.assertRaisesRegex(TypeError, r"threads must be an int, got float"):
            zynqtag.Detector(threads=2.0)
        with self.assertRaisesRegex(TypeError, r"sigma must be a number, got str"):
            zynqtag.Detector(sigma="0.8")
        with self.assertRaisesRegex(TypeError, r"decimate must be an int, got bool"):
            zynqtag.Detector(decimate=True)
        with self.assertRaisesRegex(TypeError, r"unknown parameter 'quad_decimate'.*decimate"):
            zynqtag.Detector(quad_decimate=2)
        with self.assertRaisesRegex(ValueError, r"mag_thresh=-1"):
            zynqtag.Detector(mag_thresh=-1)
        with self.assertRaisesRegex(ValueError, r"theta_thresh=.*out of range"):
            zynqtag.Detector(theta_thresh=2**70)

    def test_families_refused(self):
        with self.assertRaisesRegex(ValueError, r"tag99h9.*tag36h11"):
            zynqtag.Detector(["tag99h9"])
        with self.assertRaisesRegex(ValueError, r"no tag family"):
            zynqtag.Detector([])
        with self.assertRaisesRegex(TypeError, r"must be a str, got int"):
            zynqtag.Detector([36])
        with self.assertRaisesRegex(TypeError, r"list of family names, got int"):
            zynqtag.Detector(36)


class BadInput(unittest.TestCase):
    det = zynqtag.Detector()

    def test_dtypes(self):
        for dt in (np.float64, np.float32, np.uint16, np.int8, np.int16, bool):
            with self.subTest(dtype=dt):
                with self.assertRaises(TypeError) as cm:
                    self.det.detect(np.zeros((64, 64), dt))
                self.assertIn("uint8", str(cm.exception))
                self.assertIn("got dtype " + str(np.dtype(dt)), str(cm.exception))

    def test_shapes(self):
        with self.assertRaisesRegex(ValueError, r"got shape \(48, 64, 3\) \(a colour image"):
            self.det.detect(np.zeros((48, 64, 3), np.uint8))
        with self.assertRaisesRegex(ValueError, r"got shape \(64,\)"):
            self.det.detect(np.zeros(64, np.uint8))
        with self.assertRaisesRegex(ValueError, r"got shape \(\)"):
            self.det.detect(np.zeros((), np.uint8))
        with self.assertRaisesRegex(ValueError, r"8x8 is smaller than 16x16"):
            self.det.detect(np.zeros((8, 8), np.uint8))
        with self.assertRaisesRegex(ValueError, r"img is empty, shape \(0, 5\)"):
            self.det.detect(np.zeros((0, 5), np.uint8))

    def test_not_an_array(self):
        with self.assertRaisesRegex(TypeError, r"numpy uint8 array, got list"):
            self.det.detect([[0] * 32] * 32)
        with self.assertRaisesRegex(TypeError, r"got NoneType"):
            self.det.detect(None)

    def test_a_blank_frame_has_no_tags(self):
        self.assertEqual(self.det.detect(np.full((100, 120), 128, np.uint8)), [])


class Threads(unittest.TestCase):
    def test_detection_releases_the_gil(self):
        """Another Python thread keeps running while a frame is detected, and
        detectors in several threads give the results one thread gives."""
        img, _ = common.render("detector-large", "--size", "1920x1080",
                               "--random-tags", "tag36h11,60,15,120", "--clutter", "200",
                               "--noise", "3", "--supersample", "2")
        det = zynqtag.Detector()
        ref = sorted(d.id for d in det.detect(img))
        self.assertGreater(len(ref), 40)
        common.assert_runs_beside_python(self, lambda: det.detect(img))

        results = {}

        def each(i):
            results[i] = sorted(d.id for d in zynqtag.Detector().detect(img))

        ths = [threading.Thread(target=each, args=(i,)) for i in range(3)]
        for t in ths:
            t.start()
        for t in ths:
            t.join()
        self.assertEqual([results[i] for i in range(3)], [ref] * 3)

        # One detector shared by threads: each call has it to itself.
        shared = {}

        def same(i):
            shared[i] = sorted(d.id for d in det.detect(img))

        ths = [threading.Thread(target=same, args=(i,)) for i in range(3)]
        for t in ths:
            t.start()
        for t in ths:
            t.join()
        self.assertEqual([shared[i] for i in range(3)], [ref] * 3)


if __name__ == "__main__":
    common.main()
