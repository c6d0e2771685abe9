"""zynqtag.planes() and zynqtag.Accelerator: byte for byte what zynqtag-planes
--raw writes for the same frame (a real camera frame and a rendered one),
arrays that view the accelerator's buffers and keep them alive, the planes
fed back to the detector, and refused input."""
import gc
import os
import unittest

import numpy as np

import common
import zynqtag


def planes_program(path, sigma):
    """zynqtag-planes --raw on a file: its three planes as bytes."""
    out = common.out_dir("planes-%g" % sigma)
    common.run(common.program("zynqtag-planes"), "--raw", "--sigma", repr(sigma), "--out", out,
               path)
    stem = os.path.splitext(os.path.basename(path))[0]
    res = []
    for p in ("blur", "mag", "theta"):
        with open(os.path.join(out, "%s.%s.raw" % (stem, p)), "rb") as f:
            res.append(f.read())
    return res


class SameAsZynqtagPlanes(unittest.TestCase):
    def check(self, path, sigma):
        img = common.read_picture(path)
        blur, mag, theta = zynqtag.planes(img, sigma=sigma)
        h, w = img.shape
        for a, dt in ((blur, np.uint8), (mag, np.uint16), (theta, np.uint16)):
            self.assertEqual(a.shape, (h, w))
            self.assertEqual(a.dtype, dt)
            self.assertTrue(a.flags.c_contiguous)
        want = planes_program(path, sigma)
        # the raw files are the driver's CAPTURE buffers: packed lines, little endian
        for name, a, b in zip(("blur", "magnitude", "theta"), (blur, mag, theta), want):
            self.assertEqual(len(a.astype(a.dtype.newbyteorder("<")).tobytes()), len(b))
            self.assertTrue(a.astype(a.dtype.newbyteorder("<")).tobytes() == b,
                            "%s plane differs from zynqtag-planes --raw (sigma %g)" % (name, sigma))
        return img, (blur, mag, theta)

    def test_real_frame(self):
        path = common.real_frame("2024_SpeakerCenter_63in.jpg")
        img, (blur, mag, theta) = self.check(path, 0.8)
        self.assertGreater(int(mag.max()), 16 * 16)  # there are edges
        self.check(path, 1.37)

    def test_rendered_frame(self):
        common.render("planes-scene", "--tag", "tag36h11,1,0.1,0,0,0.6,10,20,0", "--noise", "2")
        path = os.path.join(common.out_dir("scenes"), "planes-scene.pgm")
        self.check(path, 0.8)
        self.check(path, 0.0)

    def test_any_memory_layout(self):
        img, _ = common.render("planes-layout", "--tag", "tag36h11,2,0.1,0,0,0.5")
        ref = zynqtag.planes(img)
        for a in (np.asfortranarray(img), np.pad(img, 3)[3:-3, 3:-3]):
            for x, y in zip(zynqtag.planes(a), ref):
                np.testing.assert_array_equal(x, y)

    def test_releases_the_gil(self):
        # 5120 x 2880: a call long enough (tens of ms) to be seen on a busy machine
        img = np.tile(common.read_picture(common.real_frame("2024_GeneralField1.jpg")), (4, 4))
        common.assert_runs_beside_python(self, lambda: zynqtag.planes(img))

    def test_refused(self):
        img = np.zeros((32, 32), np.uint8)
        with self.assertRaisesRegex(ValueError, r"sigma .* is outside 0\.\.2"):
            zynqtag.planes(img, sigma=2.5)
        with self.assertRaisesRegex(TypeError, r"planes: img must be a 2-D numpy uint8 array, got "
                                               r"dtype float32"):
            zynqtag.planes(img.astype(np.float32))
        with self.assertRaisesRegex(ValueError, r"smaller than 16x16"):
            zynqtag.planes(img[:10])


class Accelerator(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.img, _ = common.render("accel-scene", "--tag", "tag36h11,5,0.1,0.02,0,0.5,0,30,0",
                                   "--clutter", "10")

    def test_cpu_backend_gives_the_planes(self):
        acc = zynqtag.Accelerator(640, 480, backend="cpu")
        self.assertEqual((acc.kind, acc.device, acc.width, acc.height, acc.sigma),
                         ("cpu", "", 640, 480, 0.8))
        blur, mag, theta = acc.process(self.img)
        for x, y in zip((blur, mag, theta), zynqtag.planes(self.img)):
            np.testing.assert_array_equal(x, y)
        # views of the accelerator's buffers, read-only, kept alive by the arrays
        self.assertIsNotNone(mag.base)
        self.assertFalse(mag.flags.writeable)
        with self.assertRaises(ValueError):
            mag[0, 0] = 1
        self.assertEqual(acc.stats["frames"], 1)
        del acc
        gc.collect()
        np.testing.assert_array_equal(theta, zynqtag.planes(self.img)[2])

    def test_auto_says_what_it_took(self):
        acc = zynqtag.Accelerator(640, 480)
        self.assertIn(acc.kind, ("cpu", "v4l2"))
        if acc.kind == "cpu":
            self.assertTrue(acc.reason, "auto on the CPU says why")
            self.assertIn("auto", acc.description)
        else:
            self.assertTrue(acc.device.startswith("/dev/video"))
        self.assertIn("zynqtag.Accelerator(", repr(acc))

    def test_held_frames(self):
        acc = zynqtag.Accelerator(640, 480, backend="cpu", in_flight=2)
        a = acc.process(self.img)
        b = acc.process(self.img)
        with self.assertRaisesRegex(RuntimeError, r"all 2 frames \(in_flight\) are held"):
            acc.process(self.img)
        kept = a[1].copy()
        del a
        gc.collect()
        c = acc.process(self.img)  # a's buffers came back
        np.testing.assert_array_equal(c[1], kept)
        del b, c

    def test_planes_feed_the_detector(self):
        det = zynqtag.Detector()
        ref = [(d.id, d.corners.tolist()) for d in det.detect(self.img)]
        self.assertEqual([r[0] for r in ref], [5])
        acc = zynqtag.Accelerator(640, 480, backend="cpu")
        for planes in (acc.process(self.img), zynqtag.planes(self.img)):
            got = [(d.id, d.corners.tolist()) for d in det.detect(self.img, planes=planes)]
            self.assertEqual(got, ref)
        blur, mag, theta = zynqtag.planes(self.img)
        got = [d.id for d in det.detect(self.img, planes=(None, mag, theta))]
        self.assertEqual(got, [5])
        with self.assertRaisesRegex(TypeError, r"planes\[1\] \(magnitude\) must be a 2-D numpy "
                                               r"uint16 array, got dtype uint8"):
            det.detect(self.img, planes=(blur, blur, theta))
        with self.assertRaisesRegex(TypeError, r"planes must be \(blur, magnitude, theta\)"):
            det.detect(self.img, planes=(mag, theta))
        with self.assertRaisesRegex(ValueError, r"gray frame size differs from the planes"):
            det.detect(self.img[:200], planes=(None, mag, theta))

    def test_refused(self):
        with self.assertRaisesRegex(ValueError, r"unknown accelerator backend 'gpu'"):
            zynqtag.Accelerator(640, 480, backend="gpu")
        with self.assertRaisesRegex(ValueError, r"sigma=3\.0 is out of range: allowed 0\.\.2"):
            zynqtag.Accelerator(640, 480, sigma=3.0)
        with self.assertRaisesRegex(ValueError, r"in_flight 0"):
            zynqtag.Accelerator(640, 480, backend="cpu", in_flight=0)
        with self.assertRaisesRegex(ValueError, r"smaller than 16x16"):
            zynqtag.Accelerator(8, 8, backend="cpu")
        acc = zynqtag.Accelerator(320, 240, backend="cpu")
        with self.assertRaisesRegex(ValueError, r"640x480"):
            acc.process(self.img)


if __name__ == "__main__":
    common.main()
