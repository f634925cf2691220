"""Tests of tools/plot/bench_scaling.py on synthetic Google Benchmark files of known exponent."""

import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "tools", "plot", "bench_scaling.py")


def entry(name, label, counters, cpu, unit="us", run_type="iteration"):
    b = {"name": name, "run_type": run_type, "cpu_time": cpu, "real_time": 2 * cpu, "time_unit": unit}
    if label:
        b["label"] = label
    b.update(counters)
    return b


class BenchScaling(unittest.TestCase):
    def run_script(self, doc, *extra):
        d = tempfile.mkdtemp(prefix="bench_scaling_")
        src = os.path.join(d, "b.json")
        with open(src, "w") as f:
            f.write(doc if isinstance(doc, str) else json.dumps(doc))
        out = os.path.join(d, "b.png")
        p = subprocess.run([sys.executable, SCRIPT, src, out, *extra], capture_output=True, text=True)
        return p, out

    def test_exponents_of_power_laws(self):
        bs = []
        for m in (1, 5, 20, 50):
            # 3 m^0.5 us, one series reported in ns (an exponent does not depend on the unit)
            bs.append(entry(f"BM_L/{m}/0", "base_frames", {"closed_maps": m}, 3000 * m ** 0.5, unit="ns"))
            bs.append(entry(f"BM_L/{m}/1", "joined", {"closed_maps": m, "local_us": 600 * m ** 0.1}, 7 * m ** 1.25))
        for n in (100, 200, 500, 1000):
            bs.append(entry(f"BM_F/{n}", "full_ekf", {"features": n}, 0.002 * n ** 2.3, unit="ms"))
        bs.append(entry("BM_F/100_mean", "full_ekf", {"features": 100}, 1e9, run_type="aggregate"))
        p, out = self.run_script({"context": {}, "benchmarks": bs}, "--extra", "local_us")
        self.assertEqual(p.returncode, 0, p.stderr)
        rows = {l.split("\t")[0]: l.split("\t")[1:] for l in p.stdout.strip().splitlines()}
        self.assertEqual(rows["base_frames"][:2], ["closed_maps", "4"])
        self.assertAlmostEqual(float(rows["base_frames"][2]), 0.5, places=4)
        self.assertAlmostEqual(float(rows["joined"][2]), 1.25, places=4)
        self.assertEqual(rows["joined_local_us"][:2], ["closed_maps", "4"])
        self.assertAlmostEqual(float(rows["joined_local_us"][2]), 0.1, places=4)
        self.assertNotIn("base_frames_local_us", rows)  # its entries have no local_us
        self.assertEqual(rows["full_ekf"][:2], ["features", "4"])  # the aggregate is not a point
        self.assertAlmostEqual(float(rows["full_ekf"][2]), 2.3, places=4)
        self.assertGreater(os.path.getsize(out), 1000)
        self.assertFalse(os.path.exists(out + ".tmp.png"))

    def test_real_time_and_explicit_counter(self):
        bs = [entry(f"BM_F/{n}", None, {"features": n, "state_dim": 13 + 3 * n}, n ** 1.0) for n in (10, 100)]
        p, _ = self.run_script({"benchmarks": bs}, "--x", "features", "--time", "real")
        self.assertEqual(p.returncode, 0, p.stderr)
        name, xc, count, e = p.stdout.strip().split("\t")
        self.assertEqual((name, xc, count), ("BM_F", "features", "2"))  # no label: the family name
        self.assertAlmostEqual(float(e), 1.0, places=4)

    def test_bad_input_names_the_entry_and_writes_nothing(self):
        p, out = self.run_script({"benchmarks": [entry("BM_X/1", "x", {}, 1.0)]})
        self.assertEqual(p.returncode, 2)
        self.assertIn("benchmarks[0]", p.stderr)
        self.assertIn("closed_maps", p.stderr)
        self.assertFalse(os.path.exists(out))
        p, out = self.run_script("{not json")
        self.assertEqual(p.returncode, 2)
        self.assertIn("line 1", p.stderr)
        self.assertFalse(os.path.exists(out))
        p, out = self.run_script({"benchmarks": [entry("BM_X/1", "x", {"features": 0}, 1.0)]})
        self.assertEqual(p.returncode, 2)
        self.assertIn("positive", p.stderr)
        p, out = self.run_script({"benchmarks": [entry("BM_X/1", "x", {"features": 3}, 1.0)]}, "--time", "wall")
        self.assertEqual(p.returncode, 2)


if __name__ == "__main__":
    unittest.main()
