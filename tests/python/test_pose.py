"""Pose through zynqtag.Detector.detect(img, camera=, tag_size=): the C++ API's
result on the same image (zynqtag-detect --json, which calls
zt::estimate_tag_pose on the same corners) to the last bits, the rendered
ground truth to a millimetre, per-id sizes, and zynqtag.Camera."""
import json
import os
import unittest

import numpy as np

import common
import zynqtag

FX, FY, CX, CY = 600.0, 602.0, 330.5, 236.25
DIST = (-0.21, 0.05, 0.001, -0.0015, 0.0)
CAMERA = ",".join("%r" % v for v in (FX, FY, CX, CY) + DIST)
TAGS = ["--tag", "tag36h11,4,0.16,-0.1,0.03,0.9,15,-25,5",
        "--tag", "tag36h11,9,0.08,0.16,-0.08,0.7,-30,10,60"]


def rotation_angle_deg(Ra, Rb):
    c = (np.trace(Ra.T @ Rb) - 1) / 2
    return np.degrees(np.arccos(np.clip(c, -1, 1)))


class PoseOfRenderedTags(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.img, cls.truth = common.render("pose-scene", "--camera", CAMERA, *TAGS)
        cls.path = os.path.join(common.out_dir("scenes"), "pose-scene.pgm")
        cls.cam = zynqtag.Camera(FX, FY, CX, CY, DIST)
        cls.sizes = {4: 0.16, 9: 0.08}

    def detect(self, **kw):
        return {d.id: d for d in zynqtag.Detector().detect(self.img, camera=self.cam, **kw)}

    def test_same_as_the_cpp_api(self):
        out = common.run(common.program("zynqtag-detect"), "--json", "--camera", CAMERA,
                         "--tag-size", "4=0.16", "--tag-size", "9=0.08", self.path)
        cpp = {d["id"]: d for d in json.loads(out)["detections"]}
        py = self.detect(tag_size=self.sizes)
        self.assertEqual(sorted(py), sorted(cpp))
        for i, c in cpp.items():
            p = py[i].pose
            self.assertIsNotNone(p, py[i].pose_failure)
            self.assertEqual(p.R.shape, (3, 3))
            self.assertEqual(p.t.shape, (3,))
            # same corners, same code: equal but for the JSON's printing
            np.testing.assert_allclose(p.R.ravel(), c["pose"]["R"], rtol=0, atol=1e-12)
            np.testing.assert_allclose(p.t, c["pose"]["t"], rtol=1e-12, atol=1e-15)
            self.assertAlmostEqual(p.error, c["pose"]["error"], delta=1e-12)
            if c["pose"]["alt"] is None:
                self.assertIsNone(p.alt)
            else:
                np.testing.assert_allclose(p.alt.t, c["pose"]["alt"]["t"], rtol=1e-12)
                self.assertAlmostEqual(p.alt.error, c["pose"]["alt"]["error"], delta=1e-12)
                self.assertAlmostEqual(p.ambiguity, p.alt.error / p.error, delta=1e-9)
            std = np.sqrt(np.diag(p.covariance))
            np.testing.assert_allclose(std, c["pose"]["std"], rtol=1e-9)

    def test_close_to_the_ground_truth(self):
        py = self.detect(tag_size=self.sizes)
        for t in self.truth["tags"]:
            p = py[t["id"]].pose
            R = np.array(t["pose"]["R"]).reshape(3, 3)
            self.assertLess(np.linalg.norm(p.t - t["pose"]["t"]), 1e-3, "tag %d" % t["id"])
            self.assertLess(rotation_angle_deg(p.R, R), 0.5, "tag %d" % t["id"])
            self.assertLess(p.error, 0.1)
            self.assertIn("zynqtag.Pose(t=", repr(p))

    def test_one_size_and_missing_sizes(self):
        one = self.detect(tag_size=0.16)
        self.assertIsNotNone(one[4].pose)
        self.assertIsNotNone(one[9].pose)  # a pose, twice too far for the small tag
        self.assertAlmostEqual(one[9].pose.t[2] / self.detect(tag_size=self.sizes)[9].pose.t[2],
                               2.0, delta=1e-6)
        part = self.detect(tag_size={4: 0.16})
        self.assertIsNotNone(part[4].pose)
        self.assertIsNone(part[9].pose)
        self.assertIn("no size", part[9].pose_failure)
        fam = self.detect(tag_size={("tag36h11", 9): 0.08, 9: 1.0})
        self.assertAlmostEqual(fam[9].pose.t[2], 0.7, delta=0.01)  # (family, id) first

    def test_bad_pose_arguments(self):
        det = zynqtag.Detector()
        with self.assertRaisesRegex(ValueError, r"both camera= and tag_size="):
            det.detect(self.img, camera=self.cam)
        with self.assertRaisesRegex(ValueError, r"both camera= and tag_size="):
            det.detect(self.img, tag_size=0.1)
        with self.assertRaisesRegex(ValueError, r"tag_size=-0\.1 must be a positive size"):
            det.detect(self.img, camera=self.cam, tag_size=-0.1)
        with self.assertRaisesRegex(ValueError, r"tag_size\[4\]=0"):
            det.detect(self.img, camera=self.cam, tag_size={4: 0})
        with self.assertRaisesRegex(TypeError, r"keys are ids or \(family, id\)"):
            det.detect(self.img, camera=self.cam, tag_size={"4": 0.1})
        with self.assertRaisesRegex(TypeError, r"camera must be a zynqtag.Camera, got tuple"):
            det.detect(self.img, camera=(FX, FY, CX, CY), tag_size=0.1)
        sized = zynqtag.Camera(FX, FY, CX, CY, width=1280, height=720)
        with self.assertRaisesRegex(ValueError, r"calibrated for 1280x720 frames, the image is "
                                                r"640x480"):
            det.detect(self.img, camera=sized, tag_size=0.1)


class Camera(unittest.TestCase):
    def test_fields(self):
        c = zynqtag.Camera(FX, FY, CX, CY, DIST)
        self.assertEqual((c.fx, c.fy, c.cx, c.cy), (FX, FY, CX, CY))
        self.assertEqual(c.distortion, DIST)
        self.assertEqual(c.model, "plumb_bob")
        self.assertEqual(zynqtag.Camera(1, 1, 0, 0, np.array([[0.1, 0.2, 0, 0]])).distortion,
                         (0.1, 0.2, 0, 0, 0))
        f = zynqtag.Camera(300, 300, 320, 240, (0.1, 0.01, 0.001, 0.0001), model="equidistant")
        self.assertEqual(f.model, "equidistant")
        self.assertEqual(f.distortion, (0.1, 0.01, 0.001, 0.0001))
        self.assertIn("zynqtag.Camera(", repr(f))

    def test_parse_and_file(self):
        c = zynqtag.Camera.parse(CAMERA)
        self.assertEqual((c.fx, c.cy), (FX, CY))
        self.assertEqual(c.distortion, DIST)
        path = os.path.join(common.out_dir("camera"), "calib.yaml")
        with open(path, "w") as f:
            f.write("%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
                    "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                    "   data: [ 600., 0., 330.5, 0., 602., 236.25, 0., 0., 1. ]\n"
                    "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n"
                    "   dt: d\n   data: [ -0.21, 0.05, 0.001, -0.0015, 0. ]\n")
        c = zynqtag.Camera.from_file(path)
        self.assertEqual((c.fx, c.fy, c.cx, c.cy, c.width, c.height),
                         (FX, FY, CX, CY, 640, 480))
        with self.assertRaises(OSError):
            zynqtag.Camera.from_file(path + ".missing")

    def test_refused(self):
        with self.assertRaisesRegex(ValueError, r"fx"):
            zynqtag.Camera(0, 600, 320, 240)
        with self.assertRaisesRegex(ValueError, r"k1, k2, p1, p2\[, k3\] \(3 values given\)"):
            zynqtag.Camera(600, 600, 320, 240, (0.1, 0.2, 0.3))
        with self.assertRaisesRegex(ValueError, r"equidistant distortion is k1, k2, k3, k4"):
            zynqtag.Camera(600, 600, 320, 240, (0.1,), model="equidistant")
        with self.assertRaisesRegex(ValueError, r"'plumb_bob' or 'equidistant', got 'fisheye'"):
            zynqtag.Camera(600, 600, 320, 240, model="fisheye")
        with self.assertRaisesRegex(TypeError, r"distortion must be a sequence of numbers"):
            zynqtag.Camera(600, 600, 320, 240, "0.1,0.2")
        with self.assertRaises(ValueError):
            zynqtag.Camera.parse("600,600")


if __name__ == "__main__":
    common.main()
