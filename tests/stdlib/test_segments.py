#!/usr/bin/env python3
"""std.segments and examples/segmentation.genome outcomes, measured from the last .vtu.

- segmentation on its defaults: exactly one connected band of cells with Kruppel > 0.5
  (connected through the run's own simplices), and it spans the embryo across the
  anterior-posterior axis: it holds boundary cells of both long sides.
- raising kr_low/kr_high moves the band's mean x toward the anterior (-x) strictly
  monotonically over four settings (the defaults and three others), the band staying one spanning band each time.
- N bands from N threshold pairs: tests/stdlib/genomes/three_bands.genome gives three
  disjoint spanning bands, ordered anterior to posterior by decreasing thresholds.
Usage: test_segments.py SDSC OUT_DIR"""
import os, re, sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import sdsrun  # noqa: E402

sdsc, out = os.path.abspath(sys.argv[1]), sys.argv[2]
example = os.path.join(HERE, "..", "..", "examples", "segmentation.genome")
FAST = ["--every", "2000", "--format", "vtu"]


def spanning_band(f, values, what):
    """The one connected component of values > 0.5, checked to touch both long sides."""
    comps = f.components([v > 0.5 for v in values])
    sdsrun.check(len(comps) == 1, "%s: one connected band (found %d: sizes %s)" %
                 (what, len(comps), sorted(len(c) for c in comps)))
    band, edge = comps[0], f.boundary()
    top, bottom = max(f.y), min(f.y)
    # Long sides: boundary cells within a cell's spacing of the extreme y.
    touches_top = any(edge[i] and f.y[i] > top - 0.5 for i in band)
    touches_bottom = any(edge[i] and f.y[i] < bottom + 0.5 for i in band)
    sdsrun.check(touches_top and touches_bottom, "%s: the band spans the embryo (%d cells, y %.2f..%.2f of %.2f..%.2f)" %
                 (what, len(band), min(f.y[i] for i in band), max(f.y[i] for i in band), bottom, top))
    return band


f, wall = sdsrun.run(sdsc, example, os.path.join(out, "default"), *FAST)
band = spanning_band(f, f["Kruppel"], "segmentation defaults (%.1f s)" % wall)
width = max(f.x) - min(f.x)
xs = [f.x[i] for i in band]
sdsrun.check(max(xs) - min(xs) < width / 3, "the band is a band, not a region: %.2f..%.2f of a %.1f-long embryo" %
             (min(xs), max(xs), width))

text = open(example).read()  # the defaults' thresholds, as the genome declares them
defaults = tuple(float(re.search(r"^param %s = ([0-9.]+)" % n, text, re.M).group(1)) for n in ("kr_low", "kr_high"))
centres = {defaults: sum(xs) / len(xs)}  # measured above
for low, high in ((0.1, 0.3), (0.35, 0.65), (0.5, 0.8)):
    f, wall = sdsrun.run(sdsc, example, os.path.join(out, "kr_%g_%g" % (low, high)),
                         "--set", "kr_low=%g" % low, "--set", "kr_high=%g" % high, *FAST)
    band = spanning_band(f, f["Kruppel"], "kr_low=%g kr_high=%g (%.1f s)" % (low, high, wall))
    centres[(low, high)] = sum(f.x[i] for i in band) / len(band)
centres = [centres[k] for k in sorted(centres)]
sdsrun.check(all(b < a for a, b in zip(centres, centres[1:])),
             "higher thresholds move the band anterior, monotonically: mean x %s" %
             ", ".join("%.2f" % c for c in centres))

three = os.path.join(HERE, "genomes", "three_bands.genome")
f, wall = sdsrun.run(sdsc, three, os.path.join(out, "three_bands"), *FAST)
bands = [spanning_band(f, f[name + ".Band"], "three bands: %s (%.1f s)" % (name, wall))
         for name in ("first", "second", "third")]
sdsrun.check(not (set(bands[0]) & set(bands[1]) or set(bands[1]) & set(bands[2])), "the three bands are disjoint")
means = [sum(f.x[i] for i in b) / len(b) for b in bands]
sdsrun.check(means[0] < means[1] < means[2], "first, second, third lie anterior to posterior: mean x %s" %
             ", ".join("%.2f" % m for m in means))
