"""The module against the CLI: the same images, trees, dicts and messages."""
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from conftest import BINARY, MIRROR, SCENES, SMALL, SOURCE_DIR, cli, cli_error, cli_json


def bits(a):
    """The float32 bits (so NaN and -0 compare exactly)."""
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def cli_exr(specula, tmp_path, scene, *flags):
    out = tmp_path / "cli.exr"
    cli("render", scene, "--out", out, *flags)
    return specula.read_image(out)


def test_render_equals_the_cli_exr_bit_for_bit(specula, mirror_scene, tmp_path):
    img = mirror_scene.render(width=64, height=38, depth=3, spp=2, mip="trilinear", threads=2)
    assert img.shape == (38, 64, 4) and img.dtype == np.float32
    ref = cli_exr(specula, tmp_path, MIRROR, "--width", 64, "--height", 38, "--depth", 3, "--spp", 2, "--mip",
                  "trilinear", "--threads", 2)
    assert np.array_equal(bits(img[:, :, :3]), bits(ref[:, :, :3]))
    assert np.all(img[:, :, 3] == 1)
    # Another view of the same scene object: a preset and another accelerator.
    img2 = mirror_scene.render(preset="interactive", accel="kdtree", **SMALL)
    ref2 = cli_exr(specula, tmp_path, MIRROR, "--preset", "interactive", "--accel", "kdtree", "--width", 64,
                   "--height", 38)
    assert np.array_equal(bits(img2[:, :, :3]), bits(ref2[:, :, :3]))
    assert not np.array_equal(bits(img2[:, :, :3]), bits(img[:, :, :3]))


def test_render_shares_its_buffer_and_carries_the_timings(mirror_scene, tmp_path):
    img = mirror_scene.render(**SMALL)
    assert img.base is not None and not img.flags.owndata  # a view of the engine's buffer
    t = img.timings
    cli_t = tmp_path / "t.json"
    cli("render", MIRROR, "--out", tmp_path / "x.png", "--width", 64, "--height", 38, "--timings", cli_t)
    import json

    ref = json.load(open(cli_t))
    assert set(t) == set(ref)
    assert set(t["stages_s"]) == set(ref["stages_s"]) and set(t["settings"]) == set(ref["settings"])
    assert t["rays"] == ref["rays"]  # the same rays, counted the same way
    assert t["settings"] == ref["settings"] and t["width"] == 64 and t["scene"] == MIRROR
    # The same bytes per part: the frame 64 x 38 pixels of three floats, the scene's arrays alike.
    assert set(t["memory"]) == set(ref["memory"])
    assert t["memory"]["framebuffer_bytes"] == ref["memory"]["framebuffer_bytes"] == 64 * 38 * 12
    assert t["memory"]["geometry_bytes"] == ref["memory"]["geometry_bytes"] > 0


def test_lighting_and_viewer_equal_the_clis(specula, mirror_scene, tmp_path):
    # GL's per-vertex lighting and viewer, as keywords and as flags: the same bits, and not the defaults'.
    img = mirror_scene.render(lighting="vertex", viewer="gl", specular="blinn", threads=2, **SMALL)
    ref = cli_exr(specula, tmp_path, MIRROR, "--lighting", "vertex", "--viewer", "gl", "--specular", "blinn",
                  "--threads", 2, "--width", 64, "--height", 38)
    assert np.array_equal(bits(img[:, :, :3]), bits(ref[:, :, :3]))
    assert not np.array_equal(bits(img[:, :, :3]), bits(mirror_scene.render(threads=2, **SMALL)[:, :, :3]))
    with pytest.raises(specula.Error, match="is not one of pixel, vertex"):
        mirror_scene.render(lighting="gouraud", **SMALL)


def test_aov_equals_the_cli_aov(specula, mirror_scene, tmp_path):
    img = mirror_scene.render(**SMALL)
    for name in ("depth", "object-id"):
        ref = cli_exr(specula, tmp_path, MIRROR, "--width", 64, "--height", 38, "--aov", name)
        assert np.array_equal(bits(img.aov(name)[:, :, :3]), bits(ref[:, :, :3])), name
    with pytest.raises(specula.Error, match="aov: 'colour' is not one of"):
        img.aov("colour")


def test_inspect_equals_the_cli_json(mirror_scene):
    for x, y in ((32, 19), (5, 30)):
        tree = mirror_scene.inspect(x, y, depth=3, **SMALL)
        ref = cli_json("inspect", MIRROR, "--pixel", f"{x},{y}", "--depth", 3, "--width", 64, "--height", 38, "--json")
        assert tree == ref
        assert tree["pixel"] == [x, y] and "ray" in tree


def without_times(d):
    """`d` without measured durations (keys ending in _ms), which differ run to run."""
    if isinstance(d, dict):
        return {k: without_times(v) for k, v in d.items() if not k.endswith("_ms")}
    if isinstance(d, list):
        return [without_times(v) for v in d]
    return d


def test_info_equals_the_cli_json(mirror_scene):
    info = mirror_scene.info()
    assert any("mip_build_ms" in t for t in info["textures"])
    assert without_times(info) == without_times(cli_json("info", MIRROR, "--json"))


def test_a_bad_path_raises_the_clis_message(specula, tmp_path):
    missing = str(tmp_path / "no-such-scene.osgt")
    with pytest.raises(specula.Error) as e:
        specula.load(missing)
    assert str(e.value) == cli_error("render", missing, "--out", tmp_path / "x.png")
    assert missing in str(e.value)
    with pytest.raises(specula.Error) as e:
        specula.load(MIRROR).render(depth=99)
    assert "depth" in str(e.value)


def test_a_light_edit_changes_the_light_and_keeps_the_bvh(specula, tmp_path):
    scene = specula.load(MIRROR)
    before = scene.render(**SMALL)
    builds = scene._core.builds
    light = scene.lights[0]
    old = light.diffuse
    light.diffuse = (0.0, 0.0, 0.0, 1.0)
    assert scene.lights[0].diffuse == (0.0, 0.0, 0.0, 1.0)
    after = scene.render(**SMALL)
    assert after.accel_reused and scene._core.builds == builds  # the BVH was reused
    assert after.timings["stages_s"]["build"] == 0
    assert not np.array_equal(bits(before), bits(after))
    # Exactly the edit: the saved graph renders through the CLI to the same floats.
    saved = tmp_path / "edited.osgt"
    scene.save(saved)
    ref = cli_exr(specula, tmp_path, saved, "--width", 64, "--height", 38)
    assert np.array_equal(bits(after[:, :, :3]), bits(ref[:, :, :3]))
    # And undoing it gives the first image back.
    light.diffuse = old
    assert np.array_equal(bits(scene.render(**SMALL)), bits(before))
    # A moved light, switched off and on.
    light.position = (1.0, -2.0, 3.0)
    assert scene.lights[0].position[:3] == (1.0, -2.0, 3.0)
    light.enabled = False
    off = scene.render(**SMALL)
    light.enabled = True
    assert not np.array_equal(bits(off), bits(scene.render(**SMALL)))
    with pytest.raises(specula.Error, match="lights\\[99\\]: the scene has"):
        specula.Light(scene, 99).diffuse


def test_a_material_edit_changes_the_material_only(specula, tmp_path):
    scene = specula.load(MIRROR)
    before = scene.render(**SMALL)
    ids = before.aov("object-id")[:, :, 0]
    recursion = before.aov("recursion")[:, :, 0]
    mirror = scene.material("Mirror")
    assert mirror.reflective == pytest.approx((0.85, 0.85, 0.85))
    mirror.reflective = (0, 0, 0)
    info = scene.info(**SMALL)
    assert info["counts"]["mirrors"] == cli_json("info", MIRROR, "--json")["counts"]["mirrors"] - 1
    after = scene.render(**SMALL)
    assert after.accel_reused
    changed = np.any(bits(before) != bits(after), axis=2)
    assert changed.any()
    # Only pixels whose ray tree meets the mirror change: none where the
    # primary hit is another object and no secondary ray was cast.
    with pytest.raises(specula.Error, match="edited after this render"):
        before.aov("depth")
    untouched = (recursion == 0) & (ids > 0)
    assert untouched.sum() > changed.sum()
    assert not changed[untouched].any()
    saved = tmp_path / "edited.osgt"
    scene.save(saved)
    ref = cli_exr(specula, tmp_path, saved, "--width", 64, "--height", 38)
    assert np.array_equal(bits(after[:, :, :3]), bits(ref[:, :, :3]))
    # An osg::Material colour: the node gets its own material (the workbench's rule).
    box = scene.material("BrickBox")
    box.diffuse = (1, 0, 0, 1)
    assert box.as_dict()["own_material"] and box.diffuse == (1.0, 0.0, 0.0, 1.0)
    with pytest.raises(specula.Error, match="no node named 'Nothing'"):
        scene.material("Nothing")
    with pytest.raises(specula.Error, match="expected three numbers"):
        mirror.reflective = (1, 1)


def _slow_settings():
    # OSG's plain intersection visitor: slow enough that a render lasts seconds.
    return dict(width=640, height=380, accel="none", depth=4, spp=8, threads=1, tile_size=8)


def test_a_render_cancelled_from_another_thread_stops(specula):
    scene = specula.load(MIRROR)
    started = threading.Event()
    seen = []
    result = {}

    def progress(done, total):
        seen.append((done, total))
        if done > 0:
            started.set()

    def work():
        try:
            scene.render(progress=progress, **_slow_settings())
            result["finished"] = True
        except specula.Cancelled as e:
            result["cancelled"] = str(e)

    t = threading.Thread(target=work)
    t0 = time.monotonic()
    t.start()
    assert started.wait(60), "the render reported no tile"
    # The GIL is free while the workers render: this thread runs meanwhile.
    spins = 0
    t1 = time.monotonic()
    while time.monotonic() - t1 < 0.2:
        spins += 1
    assert spins > 1000
    scene.cancel()
    t_cancel = time.monotonic()
    t.join(30)
    assert not t.is_alive()
    assert result.get("cancelled") == "render: cancelled", result
    assert time.monotonic() - t_cancel < 2  # the whole render takes ten times longer
    done, total = seen[-1]
    assert done < total  # it stopped before the end


def test_ctrl_c_cancels_a_render(tmp_path):
    script = f"""
import sys, specula
scene = specula.load({MIRROR!r})
def progress(done, total):
    if done > 0:
        print("started", flush=True)
try:
    scene.render(progress=progress, **{_slow_settings()!r})
    print("finished")
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(7)
"""
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, env=os.environ.copy())
    line = p.stdout.readline()
    assert line.strip() == "started"
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    assert p.returncode == 7 and "interrupted" in out
    assert time.monotonic() - t0 < 2  # the whole render takes ten times longer


BENCH_ROW_FIELDS = {"scene", "label", "settings", "stages_s", "rays", "mrays_per_s", "speedup", "runs", "quoted",
                    "extrapolated", "render_cpu_s"}


def test_bench_rows_hold_every_contract_field(specula, tmp_path):
    rows = specula.bench(MIRROR, accel=["embree", "kdtree"], threads=[1], repeat=1, with_thesis=True, **SMALL)
    ref_path = tmp_path / "bench.json"
    cli("bench", MIRROR, "--accel", "embree,kdtree", "--threads", 1, "--repeat", 1, "--with-thesis", "--width", 64,
        "--height", 38, "--quiet", "--out", ref_path)
    import json

    ref = json.load(open(ref_path))
    assert [r["label"] for r in rows] == [r["label"] for r in ref["rows"]]
    for row, ref_row in zip(rows, ref["rows"]):
        assert BENCH_ROW_FIELDS <= set(row)
        assert set(row) == set(ref_row)
        assert set(row["settings"]) == set(ref_row["settings"])
        for st in ("prepare", "build", "render", "total"):
            assert set(row["stages_s"][st]) == {"median", "min", "max"}
        if not row["quoted"]:
            assert row["rays"] == ref_row["rays"]
            assert row["settings"]["width"] == 64
    assert {"machine", "scene", "rows"} <= set(rows.report)
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="needs pandas"):
            rows.as_dataframe()
    else:
        assert len(rows.as_dataframe()) == len(rows)


SWEEP_ROW_FIELDS = {"settings", "time_s", "speedup", "rmse", "psnr", "max_error", "frac_over_1_255", "pareto", "varied",
                    "rays", "ssim", "flip"}


def test_sweep_rows_hold_every_contract_field(specula, tmp_path):
    rows = specula.sweep(MIRROR, {"mip": ["off", "trilinear"], "spp": [1, 2]}, repeat=1, **SMALL)
    ref_path = tmp_path / "sweep.json"
    cli("sweep", MIRROR, "--vary", "mip=off,trilinear", "--vary", "spp=1,2", "--repeat", 1, "--width", 64, "--height",
        38, "--quiet", "--out", ref_path)
    import json

    ref = json.load(open(ref_path))
    assert len(rows) == 4 == len(ref["rows"])
    for row, ref_row in zip(rows, ref["rows"]):
        assert SWEEP_ROW_FIELDS <= set(row)
        assert set(row) == set(ref_row)
        assert row["varied"] == ref_row["varied"]
        assert row["rmse"] == ref_row["rmse"]  # the same images against the same reference
        assert row["ssim"] == ref_row["ssim"] and row["flip"] == ref_row["flip"]
        assert 0 < row["ssim"] <= 1 and 0 <= row["flip"] <= 1
    assert any(r["pareto"] for r in rows)
    assert rows.report["reference"]["label"] == ref["reference"]["label"]


def test_sweep_front_on_a_chosen_metric(specula):
    rows = specula.sweep(MIRROR, {"spp": [1, 2], "depth": [0, 2]}, repeat=1, metric="ssim", **SMALL)
    assert rows.report["metric"] == "ssim"
    for r in rows:  # the front on (time, SSIM), higher SSIM better, recomputed from the rows
        dominated = any(o is not r and o["time_s"] <= r["time_s"] and o["ssim"] >= r["ssim"] and
                        (o["time_s"] < r["time_s"] or o["ssim"] > r["ssim"]) for o in rows)
        assert r["pareto"] == (not dominated)
    with pytest.raises(Exception, match="not a metric"):
        specula.sweep(MIRROR, {"spp": [1]}, repeat=1, metric="mse", **SMALL)


def test_scaling_rows_are_the_csv(specula):
    rows = specula.scaling(triangles=[200, 800], resolutions=[(32, 18)], threads=[1], repeat=1)
    assert len(rows) == 2
    assert {"triangles", "width", "height", "threads", "accel", "render_median", "render_cpu_median"} <= set(rows[0])
    assert rows[0]["width"] == 32 and isinstance(rows[0]["render_median"], float)
    assert "Scaling study" in rows.summary


ANIMATED = os.path.join(SOURCE_DIR, "tests", "animated.osgt")
ANIMATED_VIEW = dict(width=64, height=48, eye=(0, 0, 10), center=(0, 0, 0), up=(0, 1, 0), fovy=40, depth=1)


def test_time_poses_the_scene_as_the_cli_does(specula, tmp_path):
    """load(time=) and render(time=) pose the graph by OSG's update traversal as --time does."""
    flags = ["--width", 64, "--height", 48, "--eye", "0,0,10", "--center", "0,0,0", "--up", "0,1,0", "--fovy", 40,
             "--depth", 1]
    later = specula.load(ANIMATED, time=1.25).render(**ANIMATED_VIEW)
    ref = cli_exr(specula, tmp_path, ANIMATED, "--time", 1.25, *flags)
    assert np.array_equal(bits(later[:, :, :3]), bits(ref[:, :, :3]))
    assert later.timings["settings"]["time"] == 1.25
    early = specula.load(ANIMATED).render(**ANIMATED_VIEW)
    assert not np.array_equal(bits(early[:, :, :3]), bits(later[:, :, :3]))
    # render(time=) overrides the scene's time, on a fresh graph as on the CLI.
    assert np.array_equal(bits(specula.load(ANIMATED).render(time=1.25, **ANIMATED_VIEW)[:, :, :3]),
                          bits(ref[:, :, :3]))
    with pytest.raises(specula.Error, match="time"):
        specula.load(ANIMATED).render(time=-1, **ANIMATED_VIEW)


def test_switching_to_an_osg_accelerator_extracts_the_shared_geometry_flattened(specula, tmp_path):
    # Embree traces shared geometry through instances, the OSG accelerators need it flattened:
    # one scene object renders with each, as the CLI does, and back again.
    scene_file = tmp_path / "copies.osgt"
    maker = os.path.join(os.path.dirname(BINARY), "specula_make_instanced")
    subprocess.run([maker, "--out", str(scene_file), "--copies", "4", "--triangles", "200"], check=True,
                   capture_output=True)
    scene = specula.load(str(scene_file))
    for accel in ("embree", "kdtree", "embree"):
        img = scene.render(accel=accel, **SMALL)
        ref = cli_exr(specula, tmp_path, scene_file, "--accel", accel, "--width", 64, "--height", 38)
        assert np.array_equal(bits(img[:, :, :3]), bits(ref[:, :, :3])), accel
