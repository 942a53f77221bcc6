#!/usr/bin/env python3
"""The scale study (docs/performance.md, "Scale"): how prepare, build, render and memory
grow with the number of copies of one shared mesh and with the number of unique triangles.

For every size it writes a scene with build/specula_make_instanced (N MatrixTransform copies
of one shared Geode on a grid: a procedural torus, or --model FILE), renders it with
`specula render --timings`, and reads the stage times and the `memory` object back. A size
whose flattened form is above the memory budget is refused by specula; the table says so.
The exponents are least-squares slopes of log(figure) against log(drawn triangles).

    /usr/bin/python3 scripts/scale_study.py --copies 1,10,100 --unique 10000,100000,1000000 \\
        --out scale.md

Standard library only, so it runs with the system python3.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time


def parse_list(text):
    return [int(x) for x in text.split(",") if x.strip()]


def fit_exponent(xs, ys):
    """Slope of log y against log x over the points where both are positive (None below two)."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y and y > 0]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    if sxx == 0:
        return None
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx


def run_one(args, tmp, copies, triangles):
    scene = os.path.join(tmp, f"scale-{copies}x{triangles}.osgb")
    gen = [os.path.join(args.build, "specula_make_instanced"), "--out", scene, "--copies", str(copies)]
    gen += ["--model", args.model] if args.model else ["--triangles", str(triangles)]
    subprocess.run(gen, check=True)
    timings = os.path.join(tmp, "timings.json")
    if os.path.exists(timings):
        os.remove(timings)
    cmd = [os.path.join(args.build, "specula"), "render", scene, "--out", os.path.join(tmp, "image.png"),
           "--timings", timings, "--width", str(args.width), "--height", str(args.height), "--quiet"]
    if args.threads is not None:
        cmd += ["--threads", str(args.threads)]
    if args.memory_budget_mb:
        cmd += ["--memory-budget-mb", str(args.memory_budget_mb)]
    if args.instancing:
        cmd += ["--instancing", args.instancing]
    info = subprocess.run([os.path.join(args.build, "specula"), "info", scene, "--json", "--memory-budget-mb",
                           "1e9"], capture_output=True, text=True)
    counts = json.loads(info.stdout)["counts"] if info.returncode == 0 else {}
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    row = {"copies": copies, "file_bytes": os.path.getsize(scene), "wall_s": wall,
           "triangles_unique": counts.get("triangles_unique"), "triangles_drawn": counts.get("triangles_drawn")}
    if r.returncode != 0:
        os.remove(scene)
        row["refused"] = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else f"exit {r.returncode}"
        return row
    j = json.load(open(timings))
    row.update(j["stages_s"])
    row.update(j["memory"])
    if args.embree_memory:
        m = subprocess.run([os.path.join(args.build, "specula_embree_memory"), scene] +
                           (["--instancing", args.instancing] if args.instancing else []),
                           capture_output=True, text=True, check=True)
        row["bare"] = json.loads(m.stdout)
    os.remove(scene)
    return row


def mb(b):
    return f"{b / 1e6:.1f}" if b is not None else ""


def per_unique(r):
    """Specula's counted bytes (geometry + BVH) per unique triangle, and bare Embree's."""
    u = r.get("triangles_unique") or 0
    if not u:
        return "| |"
    bare = r.get("bare")
    cells = f"| {(r['geometry_bytes'] + r['bvh_bytes']) / u:.0f} |"
    if bare:
        cells += f" {bare['embree_bytes_per_unique_triangle']:.0f} | {bare['ratio']:.2f} |"
    return cells


def table(title, rows, against="triangles_drawn", against_name="drawn triangles"):
    bare = any("bare" in r for r in rows)
    out = [f"**{title}**", "",
           "| copies | unique triangles | drawn triangles | file MB | load s | prepare s | build s | render s "
           "| whole run s | geometry MB | BVH MB | peak RSS MB | counted B / unique tri |"
           + (" bare Embree B / tri | counted / bare Embree |" if bare else ""),
           "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|" + ("---:|---:|" if bare else "")]
    for r in rows:
        if "refused" in r:
            out.append(f"| {r['copies']} | {r['triangles_unique'] or ''} | {r['triangles_drawn'] or ''} | "
                       f"{mb(r['file_bytes'])} | refused: {r['refused']} |||||||| ")
            continue
        out.append(f"| {r['copies']} | {r['triangles_unique']} | {r['triangles_drawn']} | {mb(r['file_bytes'])} | "
                   f"{r['load']:.2f} | {r['prepare']:.2f} | {r['build']:.2f} | {r['render']:.3f} | "
                   f"{r['wall_s']:.2f} | {mb(r['geometry_bytes'])} | {mb(r['bvh_bytes'])} | "
                   f"{mb(r['peak_rss_bytes'])} " + per_unique(r))
    done = [r for r in rows if "refused" not in r]
    xs = [r[against] for r in done]
    exps = []
    for key, name in (("prepare", "prepare"), ("build", "build"), ("render", "render"), ("wall_s", "whole run"),
                      ("bvh_bytes", "BVH bytes"), ("peak_rss_bytes", "peak RSS")):
        e = fit_exponent(xs, [r[key] for r in done])
        if e is not None:
            exps.append(f"{name} {e:.2f}")
    out += ["", f"Fitted exponents against {against_name}: " + (", ".join(exps) if exps else "(too few sizes)"), ""]
    return "\n".join(out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default="build", help="the build folder (specula, specula_make_instanced)")
    p.add_argument("--copies", default="1,10,100,1024", help="copy counts of the shared mesh")
    p.add_argument("--triangles", type=int, default=69120, help="triangles of the shared torus (copies series)")
    p.add_argument("--unique", default="10000,100000,1000000", help="triangle counts of one unshared mesh")
    p.add_argument("--model", help="share this model instead of the torus (e.g. $SPECULA_MODELS_DIR/ogre.obj)")
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--threads", type=int)
    p.add_argument("--memory-budget-mb", type=float, help="passed to specula render")
    p.add_argument("--instancing", choices=["auto", "off"], help="passed to specula render (default: its own, auto)")
    p.add_argument("--embree-memory", action="store_true",
                   help="also build each scene bare with Embree (build/specula_embree_memory) for bytes per triangle")
    p.add_argument("--out", help="also write the Markdown tables here")
    args = p.parse_args()
    parts = []
    with tempfile.TemporaryDirectory(prefix="specula-scale-") as tmp:
        rows = []
        for n in parse_list(args.copies):
            rows.append(run_one(args, tmp, n, args.triangles))
            print(json.dumps(rows[-1]), file=sys.stderr)
        # With instancing the drawn triangles are copies x unique: the exponents are the same either way.
        parts.append(table(f"Copies of one {'model' if args.model else f'{args.triangles}-triangle torus'}", rows,
                           "copies", "copies"))
        rows = []
        if not args.model:
            for t in parse_list(args.unique):
                rows.append(run_one(args, tmp, 1, t))
                print(json.dumps(rows[-1]), file=sys.stderr)
            if rows:
                parts.append(table("Unique triangles (one mesh, one copy)", rows))
    text = "\n".join(parts)
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
