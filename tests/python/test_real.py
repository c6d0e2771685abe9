"""zynqtag.Detector on real camera frames (../shared/real) against something
this project did not write: Debian's own Python binding of libapriltag
(python3-apriltag, `apriltag.apriltag(family).detect(img)`) on the same
pixels, with the rules of tests/detect/test_real.cpp: every tag libapriltag
(quad_decimate 1) finds with a valid id, zynqtag finds, same id, same place,
corners in the same order; zynqtag reports no id outside the set's valid ones.
And the module agrees with zynqtag-detect on the same file."""
import glob
import json
import os
import unittest

import numpy as np

import common
import zynqtag

try:
    import apriltag
except ImportError:  # skipped, said by name (python3-apriltag)
    apriltag = None


def ids(spec):
    out = set()
    for part in spec.split(","):
        a, _, b = part.partition("-")
        out.update(range(int(a), int(b or a) + 1))
    return out


# name: family, valid ids (None: any), max hamming counted, files
SETS = {
    "2024": ("tag36h11", ids("1-16"), 3, "2024_*.jpg"),
    "2023": ("tag16h5", ids("1-8"), 0, "2023_AprilTags_*.png"),
    "tag36h11-640": ("tag36h11", None, 3, "apriltag_tag1_640_480.jpg"),
    "stress": ("tag36h11", ids("0-6,24-30,48-54,72-78,96-102"), 3,
               "apriltag_36h11_stress_test.png"),
}


def side(corners):
    c = np.asarray(corners)
    return np.mean(np.linalg.norm(c - np.roll(c, -1, axis=0), axis=1))


def same_tag(a_id, a_center, a_corners, b_id, b_center, b_corners):
    r = max(3.0, 0.25 * max(side(a_corners), side(b_corners)))
    return a_id == b_id and np.hypot(*(np.asarray(a_center) - b_center)) < r


class RealFrames(unittest.TestCase):
    def run_set(self, name):
        if apriltag is None:
            self.skipTest("python3-apriltag (Debian's libapriltag binding) is not installed")
        family, valid, max_ham, pattern = SETS[name]
        files = sorted(glob.glob(os.path.join(common.REAL_DIR, pattern)))
        if not files:
            self.skipTest("no %s in %s (the real frames)" % (pattern, common.REAL_DIR))
        det = zynqtag.Detector([family])
        # as tests/detect's yardstick: quad_decimate 1, no blur, 2 bits corrected
        ref = apriltag.apriltag(family, threads=1, maxhamming=2, decimate=1.0, blur=0.0,
                                refine_edges=True)

        def counted(i, hamming):
            return (valid is None or i in valid) and hamming <= max_ham

        found = yardstick = 0
        corner_err = []
        for path in files:
            img = common.read_picture(path)
            z = det.detect(img)
            frame = os.path.basename(path)
            falses = [d for d in z if not counted(d.id, d.hamming)]
            self.assertEqual(falses, [], "%s: false detections" % frame)
            found += len(z)
            for a in ref.detect(img):
                if not counted(a["id"], a["hamming"]):
                    continue
                yardstick += 1
                match = [d for d in z if same_tag(d.id, d.center, d.corners, a["id"],
                                                  a["center"], a["lb-rb-rt-lt"])]
                self.assertTrue(match, "%s: libapriltag finds id %d at %s, zynqtag misses it"
                                % (frame, a["id"], a["center"]))
                # the same corner order as apriltag's binding: corner k near corner k
                corner_err.append(np.abs(match[0].corners - a["lb-rb-rt-lt"]).max())
        print("%s: %d frames, libapriltag finds %d tags, zynqtag %d; corners within %.2f px of "
              "libapriltag's (largest coordinate difference; median %.2f)"
              % (name, len(files), yardstick, found, max(corner_err, default=0),
                 float(np.median(corner_err)) if corner_err else 0))
        self.assertGreater(yardstick, 0)
        self.assertLess(max(corner_err), 2.0)
        return files

    def test_2024_field_photos(self):
        files = self.run_set("2024")
        # and the module is the program: the same detections on the same file
        path = files[0]
        rec = json.loads(common.run(common.program("zynqtag-detect"), "--json", path))
        z = zynqtag.Detector().detect(common.read_picture(path))
        self.assertEqual([d.id for d in z], [d["id"] for d in rec["detections"]])
        for d, c in zip(z, rec["detections"]):
            np.testing.assert_allclose(d.corners, c["corners"], atol=1e-3)

    def test_2023_field_photos_tag16h5(self):
        self.run_set("2023")

    def test_tag36h11_640(self):
        self.run_set("tag36h11-640")

    def test_stress_board(self):
        self.run_set("stress")


if __name__ == "__main__":
    common.main()
