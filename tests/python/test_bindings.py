"""Tests of the Python package slambot (python/): run by ctest as
PYTHONPATH=<build>/python /usr/bin/python3 -m unittest tests/python/test_bindings.py
from the source root (SLAMBOT_SOURCE gives it otherwise)."""
import filecmp
import json
import os
import shutil
import tempfile
import unittest

import numpy as np

import slambot

ROOT = os.environ.get("SLAMBOT_SOURCE", os.getcwd())
ROOM = os.path.join(ROOT, "scenarios", "room_static.yaml")
SHORT = ["duration=2"]  # 61 frames


class ScenarioTest(unittest.TestCase):
    def test_load_and_override(self):
        s = slambot.load_scenario(ROOM)
        self.assertEqual(s.name, "room_static")
        self.assertEqual(s.estimator, "monoslam")
        self.assertEqual(s.frame_count, int(s.duration * 30) + 1)
        self.assertEqual(len(s.hash), 16)
        t = slambot.load_scenario(ROOM, SHORT + ["estimator.type=dead_reckoning"])
        self.assertEqual(t.frame_count, 61)
        self.assertEqual(t.estimator, "dead_reckoning")
        self.assertNotEqual(t.hash, s.hash)  # overrides are part of the scenario's identity
        self.assertIn("dead_reckoning", t.canonical)

    def test_errors_name_the_place(self):
        with self.assertRaises(slambot.ScenarioError) as cm:
            slambot.load_scenario(ROOM, ["camera.intrinsics.fx=-3", "estimator.type=nonsense"])
        msg = str(cm.exception)
        self.assertIsInstance(cm.exception, ValueError)
        self.assertIn("camera.intrinsics.fx", msg)
        self.assertIn("estimator.type", msg)
        self.assertIn("<override 1>", msg)
        self.assertEqual(len(msg.splitlines()), 2)  # both errors, one line each
        with self.assertRaises(slambot.ScenarioError) as cm:
            slambot.load_scenario_text("duration: 5\ncamera:\n  frame_rate: oops\n", "bad.yaml")
        self.assertRegex(str(cm.exception), r"bad\.yaml:3:\d+: error: camera\.frame_rate")
        with self.assertRaises(slambot.ScenarioError):
            slambot.load_scenario(os.path.join(ROOT, "no", "such.yaml"))


class SimulateTest(unittest.TestCase):
    def test_truth_and_measurements(self):
        s = slambot.load_scenario(ROOM, SHORT)
        d = slambot.simulate(s)
        self.assertEqual(d["t"].shape, (61,))
        self.assertEqual(d["T_wc"].shape, (61, 4, 4))
        R = d["T_wc"][:, :3, :3]
        np.testing.assert_allclose(np.einsum("nij,nkj->nik", R, R), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
        m = d["measurements"]
        n = len(m["id"])
        self.assertGreater(n, 61 * 20)
        for k in ("frame", "sigma", "depth", "object", "moving", "outlier"):
            self.assertEqual(m[k].shape, (n,))
        self.assertEqual(m["uv"].shape, (n, 2))
        # The static room: nothing moves, no outliers; the pixel noise has the claimed sd.
        self.assertFalse(m["moving"].any())
        self.assertFalse(m["outlier"].any())
        r = (m["uv"] - m["uv_true"]) / m["sigma"][:, None]
        self.assertLess(abs(r.std() - 1.0), 0.05)  # n > 2000 per axis: sd of the sd about 0.015
        self.assertLess(abs(r.mean()), 0.05)
        self.assertTrue((m["depth"] > 0).all())
        # Same scenario, seed and run: the same numbers, bit for bit; another run: others.
        e = slambot.simulate(s)
        np.testing.assert_array_equal(d["measurements"]["uv"], e["measurements"]["uv"])
        self.assertFalse(np.array_equal(slambot.simulate(s, run=1)["measurements"]["uv"], m["uv"]))

    def test_planar_is_refused(self):
        p = slambot.load_scenario(os.path.join(ROOT, "scenarios", "huang_circles.yaml"))
        self.assertTrue(p.planar)
        with self.assertRaises(ValueError):
            slambot.simulate(p)


class RunTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="slambot_py_")

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def test_run_matches_its_folder(self):
        s = slambot.load_scenario(ROOM, SHORT)
        out = os.path.join(self.tmp, "run")
        r = slambot.run(s, out=out)
        self.assertEqual(r["estimator"], "monoslam")
        self.assertFalse(r["diverged"])
        m = r["metrics"]
        self.assertEqual(list(m.keys()), slambot.metrics_columns())
        self.assertEqual(m["frame"].dtype, np.int64)
        self.assertEqual(len(m["frame"]), 61)
        # The truth of the run is the simulation's.
        np.testing.assert_array_equal(r["T_wc_true"], slambot.simulate(s)["T_wc"])
        # The folder holds what the call returned: to the last bit (%.17g round-trips), except t,
        # which metrics.csv writes to the nanosecond.
        f = slambot.read_run(out)
        for k, v in m.items():
            if k == "t":
                np.testing.assert_allclose(f["metrics"][k], v, rtol=0, atol=5e-10)
            else:
                np.testing.assert_array_equal(f["metrics"][k], v, err_msg=k)
        self.assertEqual(f["summary"]["estimator"], r["summary"]["estimator"])
        np.testing.assert_allclose(f["T_wc_est"], r["T_wc_est"], atol=1e-12)
        np.testing.assert_allclose(f["P_pose"], r["P_pose"], rtol=1e-12, atol=1e-30)
        # NEES recomputed from the returned pose, truth and covariance: position block.
        dp = r["T_wc_true"][:, :3, 3] - r["T_wc_est"][:, :3, 3]
        nees_p = np.einsum("ni,nij,nj->n", dp, np.linalg.inv(r["P_pose"][:, :3, :3]), dp)
        np.testing.assert_allclose(nees_p, m["nees_position"], rtol=1e-6)
        lm = r["landmarks"]
        self.assertEqual(len(lm["id"]), len(f["landmarks"]["id"]))
        conv = lm["converged"]
        self.assertGreater(conv.sum(), 10)
        err = np.linalg.norm(lm["p_w"][conv] - lm["p_w_true"][conv], axis=1)
        self.assertLess(np.median(err), 0.05)
        # An existing folder is refused before the run, unless force.
        with self.assertRaises(RuntimeError):
            slambot.run(s, out=out)
        slambot.run(s, out=out, force=True)

    def test_batch_is_deterministic_and_readable(self):
        s = slambot.load_scenario(ROOM, SHORT)
        a, b = os.path.join(self.tmp, "a"), os.path.join(self.tmp, "b")
        sa = slambot.mc(s, runs=4, out=a, jobs=1)
        sb = slambot.mc(s, runs=4, out=b, jobs=2)
        self.assertEqual(sa["completed"], 4)
        self.assertTrue(filecmp.cmp(os.path.join(a, "anees.csv"), os.path.join(b, "anees.csv"), shallow=False))
        with open(os.path.join(a, "mc_summary.json")) as fa:
            self.assertEqual(json.load(fa), sa)
        bt = slambot.read_batch(a)
        self.assertEqual(list(bt["run_ids"]), [0, 1, 2, 3])
        self.assertEqual(bt["metrics"]["nees_pose"].shape, (4, 61))
        np.testing.assert_allclose(np.nanmean(bt["metrics"]["nees_pose"], axis=0), bt["anees"]["anees_pose"], rtol=1e-12)
        with self.assertRaises(ValueError):
            slambot.mc(s, runs=0, out=os.path.join(self.tmp, "c"))
        with self.assertRaises(FileNotFoundError):
            slambot.read_batch(os.path.join(self.tmp, "nothing"))


if __name__ == "__main__":
    unittest.main()
