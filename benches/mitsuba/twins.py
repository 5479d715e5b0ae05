"""Mitsuba 3 twins of Lustre's scenes (scenes/spheres.lua, metal.lua, envmap.lua, many_lights.lua,
glass.lua).

The scenes are written out below as plain Python data that mirrors the Lua tables key for key (no Lua
parser); `build(name, ...)` translates one into a `mi.load_dict` dictionary. Keep SCENES in sync with
the .lua files by hand.

Translation (Lustre contract, shared/design.md §2  ->  Mitsuba 3):
  camera perspective {origin,target,up,fov,fov_axis}
        -> 'perspective', to_world = ScalarTransform4f().look_at(origin, target, up), same fov/fov_axis
  film {width,height,filter="box"}
        -> 'hdrfilm', rfilter 'box', pixel_format 'rgb' (Mitsuba's default filter is gaussian)
  integrator path {max_depth}   -> 'path', same max_depth (same counting), rr_depth left at 5
  light point {position, intensity W/sr}     -> 'point' {position, intensity}
  light area {shape rectangle, radiance}     -> 'rectangle' shape with an 'area' emitter and a black
                                                 'diffuse' bsdf (Lustre's light shapes do not reflect)
  light constant {radiance}                  -> 'constant' {radiance}
  light envmap {file, scale, to_world}       -> 'envmap' {filename (resolved against scenes/), scale,
                                                 to_world}: the same lat-long orientation (+y up)
  to_world look_at {origin, target, up}      -> ScalarTransform4f().look_at(origin, target, up)
  lambert {reflectance}         -> twosided(diffuse)
  dielectric {int_ior|ior, ext_ior}             -> 'dielectric' (not twosided: the normal's side is outside)
  rough_dielectric {distribution, alpha_u, alpha_v | alpha, int_ior, ext_ior}
        -> 'roughdielectric' {same keys, sample_visible} (Lustre's default distribution is ggx,
           Mitsuba's beckmann: the twin always passes it)
  microfacet {ggx, alpha_u, alpha_v, reflectance}
        -> twosided(roughconductor, material 'none', distribution 'ggx', sample_visible,
                    specular_reflectance = reflectance)  (a perfect conductor times reflectance)
  rectangle {to_world}          -> 'rectangle' {to_world}  (both: [-1,1]^2 in xy, normal +z, tangent +x)
  sphere {center, radius, to_world} -> 'sphere' {to_world = M_steps @ T(center) @ S(radius)}
        Both Lustre and Mitsuba 3 put the sphere's pole on local +z, u = phi/2pi about z from +x,
        v = theta/pi, and use tangent = dp/du (the azimuthal direction) for anisotropic BSDFs, with the
        binormal n x t; so alpha_u runs around the pole in both.

Lustre surfaces are two-sided (the shading frame flips toward the viewer); Mitsuba's BSDFs are one-sided,
hence the 'twosided' wrappers. Emission stays one-sided in both (along the rectangle's +z normal).
"""

import os

# ---------------------------------------------------------------------------------------------------
# The scenes, mirroring the Lua files.
# ---------------------------------------------------------------------------------------------------

SCENES = {
    # scenes/envmap.lua: a brushed-metal and a matte sphere on a floor under an HDR sky.
    "envmap": {
        "film": {"width": 512, "height": 320, "spp": 64, "filter": "box"},
        "camera": {"type": "perspective", "origin": [0, 1.4, 6], "target": [0, 0.8, 0],
                   "up": [0, 1, 0], "fov": 42, "fov_axis": "x"},
        "integrator": {"type": "path", "max_depth": 6},
        "lights": [
            {"type": "envmap", "file": "envmaps/sky.exr", "scale": 1,
             "to_world": [{"rotate": [0, 1, 0, 270]}]},
        ],
        "materials": {
            "floor": {"type": "lambert", "reflectance": [0.45, 0.45, 0.45]},
            "matte": {"type": "lambert", "reflectance": [0.7, 0.25, 0.15]},
            "steel": {"type": "microfacet", "distribution": "ggx", "alpha_u": 0.04, "alpha_v": 0.3,
                      "reflectance": [0.92, 0.9, 0.88]},
        },
        "shapes": [
            {"type": "rectangle", "to_world": [{"scale": 8}, {"rotate": [1, 0, 0, -90]}],
             "material": "floor"},
            {"type": "sphere", "radius": 0.9, "material": "steel",
             "to_world": [{"rotate": [1, 0, 0, -90]}, {"translate": [-1.05, 0.9, 0]}]},
            {"type": "sphere", "radius": 0.7, "material": "matte",
             "to_world": [{"translate": [1.15, 0.7, 0.3]}]},
        ],
    },
    # scenes/spheres.lua: Lambert spheres on a floor, lit by a point light, a rectangular area light
    # and a dim sky.
    "spheres": {
        "film": {"width": 512, "height": 384, "spp": 64, "filter": "box"},
        "camera": {"type": "perspective", "origin": [0, 2.2, 7], "target": [0, 0.8, 0],
                   "up": [0, 1, 0], "fov": 45, "fov_axis": "x"},
        "integrator": {"type": "path", "max_depth": 6},
        "lights": [
            {"type": "point", "position": [-3, 5, 3], "intensity": [30, 28, 25]},
            {"type": "area", "radiance": [6, 6, 6],
             "shape": {"type": "rectangle",
                       "to_world": [{"scale": 0.8}, {"rotate": [1, 0, 0, 90]},
                                    {"translate": [1.5, 4, 1]}]}},
            {"type": "constant", "radiance": [0.05, 0.06, 0.08]},
        ],
        "materials": {
            "floor": {"type": "lambert", "reflectance": [0.6, 0.6, 0.6]},
            "red":   {"type": "lambert", "reflectance": [0.7, 0.15, 0.1]},
            "green": {"type": "lambert", "reflectance": [0.15, 0.6, 0.2]},
            "blue":  {"type": "lambert", "reflectance": [0.15, 0.25, 0.7]},
        },
        "shapes": [
            {"type": "rectangle", "to_world": [{"scale": 6}, {"rotate": [1, 0, 0, -90]}],
             "material": "floor"},
            {"type": "sphere", "center": [-1.6, 0.8, 0], "radius": 0.8, "material": "red"},
            {"type": "sphere", "center": [0, 0.8, -0.6], "radius": 0.8, "material": "green"},
            {"type": "sphere", "center": [1.6, 0.8, 0], "radius": 0.8, "material": "blue"},
        ],
    },
    # scenes/metal.lua: a brushed-metal sphere, anisotropic GGX, rough across the tangent (which runs
    # around the pole); the pole is turned to +y.
    "metal": {
        "film": {"width": 512, "height": 384, "spp": 64, "filter": "box"},
        "camera": {"type": "perspective", "origin": [0, 1.6, 6], "target": [0, 1, 0],
                   "up": [0, 1, 0], "fov": 40, "fov_axis": "x"},
        "integrator": {"type": "path", "max_depth": 6},
        "lights": [
            {"type": "area", "radiance": [12, 12, 12],
             "shape": {"type": "rectangle",
                       "to_world": [{"scale": [1.2, 0.3, 1]}, {"rotate": [1, 0, 0, 120]},
                                    {"translate": [-1, 4, 3]}]}},
            {"type": "point", "position": [3, 3, 2], "intensity": [12, 12, 12]},
            {"type": "constant", "radiance": [0.08, 0.08, 0.1]},
        ],
        "materials": {
            "floor": {"type": "lambert", "reflectance": [0.4, 0.4, 0.4]},
            "steel": {"type": "microfacet", "distribution": "ggx", "alpha_u": 0.05,
                      "alpha_v": 0.35, "reflectance": [0.9, 0.9, 0.9]},
        },
        "shapes": [
            {"type": "rectangle", "to_world": [{"scale": 6}, {"rotate": [1, 0, 0, -90]}],
             "material": "floor"},
            {"type": "sphere", "radius": 1, "material": "steel",
             "to_world": [{"rotate": [1, 0, 0, -90]}, {"translate": [0, 1, 0]}]},
        ],
    },
}

SCENES["glass"] = {
    # scenes/glass.lua: a smooth glass sphere and an anisotropic frosted one (pole turned to +y) on
    # a floor under an area light, coloured spheres behind them.
    "film": {"width": 512, "height": 320, "spp": 64, "filter": "box"},
    "camera": {"type": "perspective", "origin": [0, 1.5, 6], "target": [0, 0.8, 0],
               "up": [0, 1, 0], "fov": 42, "fov_axis": "x"},
    "integrator": {"type": "path", "max_depth": 12},
    "lights": [
        {"type": "area", "radiance": [8, 8, 8],
         "shape": {"type": "rectangle",
                   "to_world": [{"scale": [1.5, 1, 1]}, {"rotate": [1, 0, 0, 90]},
                                {"translate": [0.5, 4, 1.5]}]}},
        {"type": "constant", "radiance": [0.1, 0.11, 0.13]},
    ],
    "materials": {
        "floor": {"type": "lambert", "reflectance": [0.5, 0.5, 0.5]},
        "red": {"type": "lambert", "reflectance": [0.75, 0.12, 0.08]},
        "yellow": {"type": "lambert", "reflectance": [0.8, 0.65, 0.1]},
        "blue": {"type": "lambert", "reflectance": [0.1, 0.25, 0.75]},
        "glass": {"type": "dielectric", "int_ior": 1.5},
        "frosted": {"type": "rough_dielectric", "distribution": "ggx", "alpha_u": 0.05,
                    "alpha_v": 0.3, "int_ior": 1.5},
    },
    "shapes": [
        {"type": "rectangle", "to_world": [{"scale": 8}, {"rotate": [1, 0, 0, -90]}],
         "material": "floor"},
        {"type": "sphere", "center": [-1.05, 0.85, 0], "radius": 0.85, "material": "glass"},
        {"type": "sphere", "radius": 0.85, "material": "frosted",
         "to_world": [{"rotate": [1, 0, 0, -90]}, {"translate": [1.05, 0.85, 0]}]},
        {"type": "sphere", "center": [-1.5, 0.4, -2.2], "radius": 0.4, "material": "red"},
        {"type": "sphere", "center": [0, 0.4, -2.6], "radius": 0.4, "material": "yellow"},
        {"type": "sphere", "center": [1.6, 0.4, -2.2], "radius": 0.4, "material": "blue"},
    ],
}


def _many_lights():
    """scenes/many_lights.lua: the same loops, so the 1088 emitters match the Lua ones."""
    import math
    lights = []
    n = 32
    for i in range(n):
        for j in range(n):
            x = -5 + 10 * (i + 0.5) / n
            z = -5 + 10 * (j + 0.5) / n
            y = 2.6 + 0.25 * math.sin(0.9 * x) * math.cos(0.7 * z)
            h = (i + j) / (2 * n - 2) * 2 * math.pi
            r = 0.55 + 0.45 * math.cos(h)
            g = 0.55 + 0.45 * math.cos(h - 2.094)
            b = 0.55 + 0.45 * math.cos(h + 2.094)
            lights.append({"type": "area", "radiance": [14 * r, 14 * g, 14 * b],
                           "shape": {"type": "rectangle",
                                     "to_world": [{"scale": 0.04}, {"rotate": [1, 0, 0, 90]},
                                                  {"translate": [x, y, z]}]}})
    for k in range(64):
        a = 2 * math.pi * k / 64
        lights.append({"type": "area", "radiance": [30, 22, 12],
                       "shape": {"type": "sphere",
                                 "center": [1.6 * math.cos(a) - 0.6, 0.06, 1.6 * math.sin(a)],
                                 "radius": 0.02}})
    return {
        "film": {"width": 480, "height": 320, "spp": 16, "filter": "box"},
        "camera": {"type": "perspective", "origin": [0, 1.5, 5.6], "target": [0, 0.35, 0],
                   "up": [0, 1, 0], "fov": 48, "fov_axis": "x"},
        "integrator": {"type": "path", "max_depth": 4},
        "lights": lights,
        "materials": {
            "floor": {"type": "microfacet", "distribution": "ggx", "alpha_u": 0.06,
                      "alpha_v": 0.28, "reflectance": [0.8, 0.8, 0.82]},
            "steel": {"type": "microfacet", "distribution": "ggx", "alpha_u": 0.04,
                      "alpha_v": 0.3, "reflectance": [0.92, 0.9, 0.88]},
            "cloth": {"type": "microfacet", "distribution": "ggx", "alpha_u": 0.2,
                      "alpha_v": 0.55, "reflectance": [0.7, 0.12, 0.16]},
        },
        # The cloth's weave frame map has no Mitsuba counterpart: the twin is the Lua scene with
        # the map replaced by the identity (--set 'shapes[3].frame_map={type="rotate"}').
        "shapes": [
            {"type": "rectangle", "to_world": [{"scale": 8}, {"rotate": [1, 0, 0, -90]}],
             "material": "floor"},
            {"type": "sphere", "radius": 0.7, "material": "steel",
             "to_world": [{"rotate": [1, 0, 0, -90]}, {"translate": [-0.6, 0.7, 0]}]},
            {"type": "rectangle", "material": "cloth",
             "to_world": [{"scale": [1.1, 0.9, 1]}, {"rotate": [1, 0, 0, -90]},
                          {"rotate": [0, 1, 0, 25]}, {"translate": [1.7, 0.01, 0.9]}]},
        ],
    }


SCENES["many_lights"] = _many_lights()

SAMPLERS = ("independent", "multijitter", "ldsampler", "stratified", "orthogonal")


# ---------------------------------------------------------------------------------------------------
# Translation helpers. They need a Mitsuba variant set (mi.set_variant) before they are called.
# ---------------------------------------------------------------------------------------------------

def _mi():
    import mitsuba as mi
    if mi.variant() is None:
        raise RuntimeError("call mi.set_variant(...) before building a twin")
    return mi


def to_world(steps):
    """Lustre's to_world step list -> mi.ScalarTransform4f.

    Steps apply to points in the order written (the first step first): M = T_last @ ... @ T_first.
    scale: number or [x,y,z]; rotate: [ax, ay, az, degrees] (right-handed, counter-clockwise about the
    axis, as Mitsuba's rotate); translate: [x,y,z]; matrix: 16 numbers, row-major.
    """
    mi = _mi()
    T = mi.ScalarTransform4f
    m = T()
    for step in steps or []:
        if len(step) != 1:
            raise ValueError(f"a to_world step has exactly one key, got {sorted(step)}")
        (kind, val), = step.items()
        if kind == "scale":
            s = [val] * 3 if isinstance(val, (int, float)) else list(val)
            t = T().scale(s)
        elif kind == "rotate":
            ax, ay, az, deg = val
            t = T().rotate([ax, ay, az], deg)
        elif kind == "translate":
            t = T().translate(list(val))
        elif kind == "look_at":
            t = T().look_at(origin=list(val["origin"]), target=list(val["target"]),
                            up=list(val.get("up", [0, 1, 0])))
        elif kind == "matrix":
            if len(val) != 16:
                raise ValueError("matrix step needs 16 numbers (row-major)")
            t = T([[float(v) for v in val[4 * r:4 * r + 4]] for r in range(4)])
        else:
            raise ValueError(f"unknown to_world step {kind!r}")
        m = t @ m
    return m


def _rgb(v):
    return {"type": "rgb", "value": [float(x) for x in v]}


def _bsdf(mat):
    t = mat["type"]
    if t == "lambert":
        inner = {"type": "diffuse", "reflectance": _rgb(mat["reflectance"])}
    elif t == "microfacet":
        inner = {"type": "roughconductor", "material": "none",
                 "distribution": mat.get("distribution", "ggx"),
                 "alpha_u": float(mat["alpha_u"]), "alpha_v": float(mat["alpha_v"]),
                 "sample_visible": True,
                 "specular_reflectance": _rgb(mat.get("reflectance", [1, 1, 1]))}
    elif t in ("dielectric", "rough_dielectric"):
        # One-sided by nature: the geometric normal's side is the exterior in both renderers.
        d = {"int_ior": float(mat.get("int_ior", mat.get("ior", 1.5))),
             "ext_ior": float(mat.get("ext_ior", 1.0))}
        for k in ("specular_reflectance", "specular_transmittance"):
            if k in mat:
                d[k] = _rgb(mat[k])
        if t == "dielectric":
            return dict(d, type="dielectric")
        if "alpha" in mat:
            d["alpha"] = float(mat["alpha"])
        else:
            d["alpha_u"] = float(mat.get("alpha_u", 0.1))
            d["alpha_v"] = float(mat.get("alpha_v", 0.1))
        return dict(d, type="roughdielectric", distribution=mat.get("distribution", "ggx"),
                    sample_visible=True)
    else:
        raise ValueError(f"material type {t!r} has no Mitsuba twin")
    return {"type": "twosided", "bsdf": inner}


def _shape(sh):
    mi = _mi()
    T = mi.ScalarTransform4f
    t = sh["type"]
    if t == "rectangle":
        return {"type": "rectangle", "to_world": to_world(sh.get("to_world"))}
    if t == "sphere":
        # Unit sphere -> scale by radius -> move to center -> the to_world steps (Mitsuba does the
        # same when given center/radius and to_world together; here it is spelled out).
        local = T().translate(list(sh.get("center", [0, 0, 0]))) @ T().scale(float(sh.get("radius", 1)))
        return {"type": "sphere", "to_world": to_world(sh.get("to_world")) @ local}
    raise ValueError(f"shape type {t!r} has no Mitsuba twin")


def build(name, spp=None, sampler="independent", width=None, height=None, seed=0,
          max_depth=None, samples_per_pass=None):
    """The mi.load_dict dictionary of scene `name` ('spheres' or 'metal')."""
    mi = _mi()
    sc = SCENES[name]
    film, cam, integ = sc["film"], sc["camera"], sc["integrator"]
    if sampler not in SAMPLERS:
        raise ValueError(f"sampler {sampler!r}: expected one of {SAMPLERS}")
    d = {"type": "scene"}

    d["integrator"] = {"type": integ["type"],
                       "max_depth": int(max_depth if max_depth is not None else integ["max_depth"])}
    if samples_per_pass:
        d["integrator"]["samples_per_pass"] = int(samples_per_pass)

    d["sensor"] = {
        "type": "perspective",
        "to_world": mi.ScalarTransform4f().look_at(origin=cam["origin"], target=cam["target"],
                                                   up=cam["up"]),
        "fov": float(cam["fov"]),
        "fov_axis": cam.get("fov_axis", "x"),
        "film": {"type": "hdrfilm",
                 "width": int(width or film["width"]), "height": int(height or film["height"]),
                 "pixel_format": "rgb", "component_format": "float32",
                 "rfilter": {"type": film.get("filter", "box")}},
        "sampler": {"type": sampler, "sample_count": int(spp or film["spp"]), "seed": int(seed)},
    }

    bsdfs = {}
    for mname, mat in sc["materials"].items():
        bsdfs[mname] = _bsdf(mat)
        d["bsdf_" + mname] = dict(bsdfs[mname], id="bsdf_" + mname)

    for i, L in enumerate(sc["lights"]):
        t = L["type"]
        if t == "point":
            d[f"light{i}"] = {"type": "point", "position": [float(x) for x in L["position"]],
                              "intensity": _rgb(L["intensity"])}
        elif t == "constant":
            d[f"light{i}"] = {"type": "constant", "radiance": _rgb(L["radiance"])}
        elif t == "envmap":
            scenes = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scenes")
            d[f"light{i}"] = {"type": "envmap",
                              "filename": os.path.normpath(os.path.join(scenes, L["file"])),
                              "scale": float(L.get("scale", 1)),
                              "to_world": to_world(L.get("to_world"))}
        elif t == "area":
            shape = _shape(L["shape"])
            shape["emitter"] = {"type": "area", "radiance": _rgb(L["radiance"])}
            shape["bsdf"] = {"type": "diffuse", "reflectance": _rgb([0, 0, 0])}
            d[f"light{i}"] = shape
        else:
            raise ValueError(f"light type {t!r} has no Mitsuba twin")

    for i, sh in enumerate(sc["shapes"]):
        shape = _shape(sh)
        shape["bsdf"] = {"type": "ref", "id": "bsdf_" + sh["material"]}
        d[f"shape{i}"] = shape
    return d


def load(name, **kw):
    return _mi().load_dict(build(name, **kw))


if __name__ == "__main__":
    import pprint
    import sys
    import mitsuba as mi
    mi.set_variant("scalar_rgb")
    for n in (sys.argv[1:] or SCENES):
        print(f"== {n}")
        pprint.pprint(build(n))
        print(load(n))
