"""Tweak a light and compare: move the scene's first light, dim the
directional one, render before and after, and plot both with their
difference. The edits change the OSG graph as the workbench's Lights panel
does; the second render re-extracts the scene and reuses the BVH.

    PYTHONPATH=build/python /usr/bin/python3 examples/tweak_light.py [--out DIR] [--quick]
"""
import os

import numpy as np

from _common import MIRROR, arguments

import specula
from specula.plot import save


def main():
    a = arguments(__doc__.splitlines()[0])
    size = dict(width=128, height=76) if a.quick else dict(width=510, height=302)
    scene = specula.load(MIRROR)
    before = scene.render(**size)

    key, sun = scene.lights[0], scene.lights[3]
    x, y, z, w = key.position
    key.position = (x + 1.5, y, z - 0.5)  # the point light to the right and down
    sun.diffuse = tuple(0.3 * c for c in sun.diffuse[:3]) + (1.0,)
    after = scene.render(**size)

    diff = np.abs(after[:, :, :3] - before[:, :, :3]).max(axis=2)
    changed = float((diff > 1 / 255).mean())
    print(f"{key.path}: moved to {key.position[:3]}; {sun.path}: diffuse {sun.diffuse[:3]}")
    print(f"render before {before.timings['stages_s']['render'] * 1e3:.1f} ms, after "
          f"{after.timings['stages_s']['render'] * 1e3:.1f} ms; BVH reused: {after.accel_reused}")
    print(f"{100 * changed:.1f}% of the pixels changed by more than 1/255")

    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.2))
    for ax, img, title in ((axes[0], before, "before"), (axes[1], after, "after")):
        ax.imshow(np.clip(img[:, :, :3], 0, 1))
        ax.set_title(title)
    im = axes[2].imshow(diff, cmap="magma")
    axes[2].set_title("|after - before| (max over RGB)")
    fig.colorbar(im, ax=axes[2], fraction=0.03)
    for ax in axes:
        ax.set_axis_off()
    out = os.path.join(a.out, "tweak_light.png")
    save(fig, out)
    print("wrote", out)


if __name__ == "__main__":
    main()
