"""Explain a pixel: find the pixel whose ray tree goes deepest (the mirror,
seen through the recursion AOV), inspect it, print its tree, and plot where
its colour comes from: each light's ambient, diffuse and specular terms at
the primary hit, and what the secondary rays brought back.

    PYTHONPATH=build/python /usr/bin/python3 examples/explain_pixel.py [--out DIR] [--quick]
"""
import os

import numpy as np

from _common import MIRROR, arguments

import specula
from specula.plot import save, set_series


def walk(ray, depth=0):
    hit = ray["hit"]
    where = hit["node_path"] if hit else "background"
    print(f"{'  ' * depth}{ray['kind']:<10} -> {where}  colour {np.round(ray['color'], 4).tolist()}")
    for light in ray["lights"]:
        print(f"{'  ' * depth}  light {light['name']}: {light['shadow']['outcome']}")
    for child in ray["children"]:
        walk(child, depth + 1)


def main():
    a = arguments(__doc__.splitlines()[0])
    size = dict(width=128, height=76) if a.quick else dict(width=510, height=302)
    scene = specula.load(MIRROR)
    img = scene.render(depth=3, **size)
    recursion = img.aov("recursion")[:, :, 0]
    y, x = np.unravel_index(np.argmax(recursion), recursion.shape)
    tree = scene.inspect(int(x), int(y), depth=3, **size)
    print(f"pixel ({x}, {y}): colour {tree['color']}, {tree['rays']['total']} rays, {tree['generations']} bounces")
    walk(tree["ray"])

    root = tree["ray"]
    labels, parts = [], []
    for light in root["lights"]:
        for term in ("ambient", "diffuse", "specular"):
            if term in light:
                labels.append(f"{os.path.basename(light['name'])}\n{term}")
                parts.append(np.array(light[term]))
    for child in root["children"]:
        labels.append(f"{child['kind']}\n(weighted)")
        parts.append(np.array(child["weight"]) * np.array(child["color"]))
    parts = np.array(parts)

    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 3.8), gridspec_kw={"width_ratios": [1, 1.6]})
    left.imshow(np.clip(img[:, :, :3], 0, 1))
    left.plot([x], [y], "o", mfc="none", mec="yellow", ms=12)
    left.set_title(f"pixel ({x}, {y})")
    left.set_axis_off()
    xs = np.arange(len(labels))
    for c, (name, colour) in enumerate((("R", "#d62828"), ("G", "#2a9d8f"), ("B", "#264653"))):
        bars = right.bar(xs + (c - 1) * 0.27, parts[:, c], width=0.27, color=colour, label=name)
        set_series(bars, name)
    right.set_xticks(xs)
    right.set_xticklabels(labels, fontsize=7)
    right.set_ylabel("contribution to the pixel")
    right.set_title("where the colour comes from (primary hit)")
    right.legend()
    out = os.path.join(a.out, "explain_pixel.svg")
    save(fig, out)
    print("wrote", out)


if __name__ == "__main__":
    main()
