"""Runs docs/examples/dead_reckoning_vs_monoslam.py (50 + 50 runs, as docs/results.md states) and
checks that every table row it prints appears verbatim in docs/results.md and that it drew its
figure: the documented numbers are the ones the Python path reproduces today.
Usage: check_example.py OUT_DIR (run from the source root)."""
import os
import subprocess
import sys

out = sys.argv[1]
res = subprocess.run([sys.executable, "docs/examples/dead_reckoning_vs_monoslam.py", "--out", out],
                     capture_output=True, text=True)
sys.stdout.write(res.stdout)
sys.stderr.write(res.stderr)
if res.returncode != 0:
    sys.exit("the example failed with exit code %d" % res.returncode)
rows = [line for line in res.stdout.splitlines() if line.startswith("|")]
if len(rows) != 4:
    sys.exit("expected a header, a rule and two rows, got %d table lines" % len(rows))
with open("docs/results.md", encoding="utf-8") as f:
    doc = f.read()
missing = [r for r in rows if r not in doc]
if missing:
    sys.exit("docs/results.md does not have these lines of the example's table:\n" + "\n".join(missing))
png = os.path.join(out, "dead_reckoning_vs_monoslam.png")
if not os.path.exists(png) or os.path.getsize(png) < 10000:
    sys.exit(png + ": missing or too small for a figure")
print("docs/results.md has all %d lines of the table" % len(rows))
