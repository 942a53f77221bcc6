"""Specula from Python: load a scene, edit its lights and materials, render
to NumPy, explain a pixel, benchmark and sweep.

Every call runs the engine functions the `specula` CLI verbs run (the
compiled half is ``specula._specula``); dicts are the CLI's JSON. See
docs/python.md.

    import specula
    scene = specula.load("scenes/mirror-lights.osgt")
    img = scene.render(width=320, height=190, depth=2)
    img.timings["stages_s"]["render"], img[100, 160, :3]
"""
import json as _json
import warnings as _warnings

import numpy as _np

from . import _specula

Error = _specula.Error
"""Any error the CLI reports as `specula VERB: error: MESSAGE`; str(e) is MESSAGE."""
Cancelled = _specula.Cancelled
"""A render cancelled with Scene.cancel() (a subclass of Error)."""

__all__ = ["load", "Scene", "bench", "sweep", "scaling", "read_image", "Error", "Cancelled", "Rows"]

_CAMERA_KEYS = ("eye", "center", "up", "fovy")


def _settings_json(settings):
    """Keyword settings as preset keys (core/render/preset.h): width, height,
    depth, threads, spp, tile_size, accel, mip, specular, lighting, viewer, texgen,
    fresnel,
    shadow_through_glass, headlight, cull_*, preset; eye/center/up/fovy
    (or camera={...}) for the camera."""
    s = {}
    camera = dict(settings.pop("camera", None) or {})
    for k in _CAMERA_KEYS:
        if k in settings:
            camera[k] = settings.pop(k)
    if "tile" in settings:
        settings["tile_size"] = settings.pop("tile")
    for k, v in settings.items():
        if v is None:
            continue
        s[k] = v
    if camera:
        s["camera"] = {k: (list(v) if isinstance(v, (tuple, list, _np.ndarray)) else v) for k, v in camera.items()}
    return _json.dumps(s, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o))


def _warn(messages):
    for w in messages:
        _warnings.warn(w, RuntimeWarning, stacklevel=3)


class RenderedImage(_np.ndarray):
    """A render: float32, height x width x 4 (RGB as the tracer computed it,
    unclamped; alpha 1), sharing the engine's buffer.

    ``timings`` is the dict `specula render --timings` writes; ``aov(name)``
    re-traces the same view for one AOV (depth, normal, albedo, object-id,
    rays, recursion, mip) as raw values, height x width x 4."""

    timings = None
    accel_reused = False

    def __array_finalize__(self, obj):
        if obj is None:
            return
        self.timings = getattr(obj, "timings", None)
        self.accel_reused = getattr(obj, "accel_reused", False)
        self._scene = getattr(obj, "_scene", None)
        self._settings = getattr(obj, "_settings", None)
        self._generation = getattr(obj, "_generation", None)

    def aov(self, name):
        if self._scene is None:
            raise Error("aov: this array is not a render")
        if self._scene._core.generation != self._generation:
            raise Error("aov: the scene was edited after this render; render it again")
        return self._scene._core.aov(self._settings, name)


def _vector_property(key, doc):
    def get(self):
        return tuple(self._get()[key])

    def set(self, value):
        self._set(key, list(value))

    return property(get, set, doc=doc)


def _scalar_property(key, doc):
    def get(self):
        return self._get()[key]

    def set(self, value):
        self._set(key, value)

    return property(get, set, doc=doc)


class Light:
    """A LightSource of the graph (the workbench's Lights panel): its osg::Light
    parameters in the light's own frame, as in the file. Setting one edits the
    graph; the next render re-extracts and keeps the BVH."""

    def __init__(self, scene, index):
        self._scene = scene
        self._index = index

    def _get(self):
        return _json.loads(self._scene._core.light(self._index))

    def _set(self, key, value):
        self._scene._core.set_light(self._index, key, _json.dumps(value))

    name = property(lambda self: self._get()["name"])
    path = property(lambda self: self._get()["path"])
    light_num = property(lambda self: self._get()["light_num"])
    enabled = _scalar_property("enabled", "GL_LIGHTn on at the root (False: OFF|OVERRIDE, as the workbench)")
    position = _vector_property("position", "(x, y, z, w); w = 0 a directional light. Three numbers keep w.")
    ambient = _vector_property("ambient", "RGBA")
    diffuse = _vector_property("diffuse", "RGBA")
    specular = _vector_property("specular", "RGBA")
    spot_direction = _vector_property("spot_direction", "(x, y, z)")
    spot_exponent = _scalar_property("spot_exponent", "GL_SPOT_EXPONENT")
    spot_cutoff = _scalar_property("spot_cutoff", "degrees; 180 = not a spot")
    constant_attenuation = _scalar_property("constant_attenuation", "")
    linear_attenuation = _scalar_property("linear_attenuation", "")
    quadratic_attenuation = _scalar_property("quadratic_attenuation", "")

    def as_dict(self):
        return self._get()

    def __repr__(self):
        d = self._get()
        return f"<specula.Light {self._index} GL_LIGHT{d['light_num']} {d['path']} position={tuple(d['position'])}>"


class Material:
    """The material in effect at a named node: the osg::Material's colours
    (editing one gives the node its own material first, as the workbench's
    Material panel) and the Photorealism keys on the node (reflective,
    transmissive, refractive_index, cast_shadow)."""

    def __init__(self, scene, node):
        self._scene = scene
        self._node = node
        self._get()  # an unknown name raises now

    def _get(self):
        return _json.loads(self._scene._core.material(self._node))

    def _set(self, key, value):
        self._scene._core.set_material(self._node, key, _json.dumps(value))

    reflective = _vector_property("reflective", "Photorealism reflectiveColor (R, G, B); non-zero = a mirror")
    transmissive = _vector_property("transmissive", "Photorealism transmissiveColor (R, G, B)")
    refractive_index = _scalar_property("refractive_index", "Photorealism refractiveIndex; 0 = not glass")
    cast_shadow = _scalar_property("cast_shadow", "Photorealism castShadow")
    ambient = _vector_property("ambient", "osg::Material ambient RGBA (front)")
    diffuse = _vector_property("diffuse", "osg::Material diffuse RGBA (front)")
    specular = _vector_property("specular", "osg::Material specular RGBA (front)")
    emission = _vector_property("emission", "osg::Material emission RGBA (front)")
    shininess = _scalar_property("shininess", "osg::Material shininess, 0-128")

    def as_dict(self):
        return self._get()

    def __repr__(self):
        return f"<specula.Material of {self._node!r} {self._get()}>"


class Scene:
    """A scene file loaded once (in the sandboxed loader process, as the CLI
    loads it). Renders, inspections and AOVs extract it with the settings
    given; edits of lights and materials change the graph, and the next call
    re-extracts, keeping the Embree BVH when the triangles did not change."""

    def __init__(self, path, time=0.0):
        self._core = _specula.Scene(str(path))
        # The simulation time renders, inspections and info use unless given time=.
        self.time = float(time)
        _warn(self._core.load_warnings)

    def _timed(self, settings):
        settings.setdefault("time", self.time)
        return settings

    @property
    def path(self):
        return self._core.path

    @property
    def lights(self):
        return [Light(self, i) for i in range(self._core.light_count())]

    def material(self, node):
        return Material(self, node)

    def info(self, **settings):
        """The dict `specula info --json` prints."""
        return _json.loads(self._core.info(_settings_json(self._timed(settings))))

    def render(self, progress=None, **settings):
        """Renders with the given settings (the CLI's render flags by their
        preset names: width, height, depth, accel, mip, spp, preset, threads,
        eye, center, up, fovy, ...). `progress(done, total)` is called with
        tiles done about every 50 ms on this thread. Ctrl-C or
        Scene.cancel() from another thread stops the render (KeyboardInterrupt
        / specula.Cancelled). ``time`` (seconds, default the scene's ``time``)
        poses the scene by OSG's update traversal, as ``--time`` does."""
        js = _settings_json(self._timed(settings))
        array, timings, warnings, reused = self._core.render(js, progress)
        _warn(warnings)
        img = array.view(RenderedImage)
        img.timings = _json.loads(timings)
        img.accel_reused = reused
        img._scene = self
        img._settings = js
        img._generation = self._core.generation
        return img

    def inspect(self, x, y, **settings):
        """Pixel (x, y)'s ray tree (y = 0 the top row) as `specula inspect --json` prints it."""
        return _json.loads(self._core.inspect(int(x), int(y), _settings_json(self._timed(settings))))

    def cancel(self):
        """Stops the render in flight on another thread (it raises specula.Cancelled)."""
        self._core.cancel()

    def save(self, path):
        """Writes the edited graph as .osgt (atomically), as File > Save does."""
        self._core.save(str(path))

    def __repr__(self):
        return f"<specula.Scene {self.path!r}>"


def load(path, time=0.0):
    """Loads a scene file; raises specula.Error with the CLI's message on a bad one.
    ``time``: the simulation time (seconds) its renders pose it at unless they say otherwise."""
    return Scene(path, time)


class Rows(list):
    """Report rows as a list of dicts; ``report`` is the whole JSON report."""

    report = None

    def as_dataframe(self):
        """The rows as a pandas DataFrame (nested dicts flattened to a.b columns). Needs pandas."""
        try:
            import pandas
        except ImportError as e:
            raise ImportError("as_dataframe() needs pandas (Debian: python3-pandas); the rows are plain dicts") from e
        return pandas.json_normalize(list(self))


def _rows(report, key="rows"):
    r = Rows(report[key])
    r.report = report
    return r


def bench(scenes, *, accel=("embree", "kdtree", "none"), threads=(1, 2), repeat=3, with_thesis=False,
          none_budget=30.0, **settings):
    """`specula bench`: rows as `bench --out FILE.json` writes them."""
    if isinstance(scenes, str):
        scenes = [scenes]
    opts = {"scenes": [str(s) for s in scenes], "accel": list(accel) if not isinstance(accel, str) else [accel],
            "threads": list(threads) if not isinstance(threads, int) else [threads], "repeat": int(repeat),
            "with_thesis": bool(with_thesis), "none_budget": float(none_budget),
            "settings": _json.loads(_settings_json(settings))}
    return _rows(_json.loads(_specula.bench(_json.dumps(opts))))


def sweep(scene, vary, *, reference=None, repeat=3, metric="rmse", **settings):
    """`specula sweep`: vary = {"mip": ["off", "aniso"], "spp": [1, 4]}; reference a
    preset name or a dict of settings (default spp 16, depth >= 8, aniso, Embree);
    metric the error the Pareto front is taken on: "rmse", "psnr", "ssim" or "flip"
    (`--metric`). Every row has rmse, psnr, ssim and flip."""
    if reference is not None and not isinstance(reference, str):
        reference = _json.loads(_settings_json(dict(reference)))
    opts = {"scene": str(scene), "vary": {k: [str(v).lower() if isinstance(v, bool) else str(v) for v in vals]
                                          for k, vals in vary.items()},
            "reference": reference, "repeat": int(repeat), "settings": _json.loads(_settings_json(settings)),
            "metric": str(metric)}
    return _rows(_json.loads(_specula.sweep(_json.dumps(opts))))


def _number(text):
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def scaling(quick=False, *, accel=None, threads=None, triangles=None, resolutions=None, repeat=None, depth=None):
    """`specula bench --scaling`: rows as its CSV holds them (numbers parsed);
    ``rows.summary`` is the Markdown summary with the fitted exponents."""
    import csv
    import io

    opts = {"quick": bool(quick)}
    for k, v in (("accel", accel), ("threads", threads), ("triangles", triangles), ("repeat", repeat),
                 ("depth", depth)):
        if v is not None:
            opts[k] = v
    if resolutions is not None:
        opts["resolutions"] = [list(r) for r in resolutions]
    text, summary = _specula.scaling(_json.dumps(opts))
    rows = Rows({k: _number(v) for k, v in row.items()} for row in csv.DictReader(io.StringIO(text)))
    rows.report = {"csv": text, "summary": summary}
    rows.summary = summary
    return rows


def read_image(path):
    """An image file as float32 height x width x 4 (the engine's reader)."""
    return _specula.read_image(str(path))
