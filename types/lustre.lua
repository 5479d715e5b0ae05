---@meta lustre
-- LuaLS annotations for Lustre scene tables and the batch API, generated from the parameter declarations:
--   cargo run --release -- plugins --luals > types/lustre.lua
-- Do not edit (tests/it/docs.rs fails when this file is stale). Put this folder on the language
-- server's `workspace.library` (the repository's .luarc.json does) and annotate a scene:
--   ---@type lustre.Scene
--   local scene = { … }
--   return scene

---A vector {x, y, z}.
---@alias lustre.Vec3 number[]
---A color {r, g, b} or one grey number.
---@alias lustre.Color number|number[]
---A color or a color map: a built-in map table, a Lua function of (u, v) or a `{ fn = … }` table.
---@alias lustre.ColorParam lustre.Color|lustre.ColorMapPlugin|lustre.ColorFunction|lustre.LuaColorMap
---Plain data: a number, string, boolean or a table of them.
---@alias lustre.Data number|string|boolean|table

---A Lua function(u, v) → tx, ty, tz, nx, ny, nz.
---@alias lustre.FrameFunction fun(u: number, v: number, x?: number, y?: number, z?: number): number|number[], number|number[]?, number?, number?, number?, number?
---A Lua function(u, v) → degrees.
---@alias lustre.AngleFunction fun(u: number, v: number): number
---A Lua function(u, v) → r, g, b.
---@alias lustre.ColorFunction fun(u: number, v: number): number|number[], number?, number?
---A Lua function(x, y) → h (µm).
---@alias lustre.HeightFunction fun(x: number, y: number): number
---A Lua function(wix, wiy, wiz, wox, woy, woz) → r, g, b.
---@alias lustre.ModelFunction fun(wix: number, wiy: number, wiz: number, wox: number, woy: number, woz: number): number, number?, number?
---A Lua function(results) → rows.
---@alias lustre.BatchRows fun(results: lustre.BatchResult[]): table[]

---Any material plugin table.
---@alias lustre.Material
---| lustre.material.lambert
---| lustre.material.mirror
---| lustre.material.microfacet
---| lustre.material.dielectric
---| lustre.material.rough_dielectric
---| lustre.material.phong_aniso
---| lustre.material.kirchhoff
---| lustre.material.tabulated
---| lustre.material.measured
---| lustre.material.yarns
---| lustre.material.microgeometry

---Any shape plugin table.
---@alias lustre.Shape
---| lustre.shape.sphere
---| lustre.shape.rectangle
---| lustre.shape.mesh
---| lustre.shape.cylinder
---| lustre.shape.tube

---Any light plugin table.
---@alias lustre.Light
---| lustre.light.point
---| lustre.light.area
---| lustre.light.constant
---| lustre.light.spot
---| lustre.light.directional
---| lustre.light.envmap

---Any integrator plugin table.
---@alias lustre.Integrator
---| lustre.integrator.path
---| lustre.integrator.direct

---Any frame map plugin table.
---@alias lustre.FrameMapPlugin
---| lustre.frame_map.stripes
---| lustre.frame_map.rotate
---| lustre.frame_map.weave

---Any color map plugin table.
---@alias lustre.ColorMapPlugin
---| lustre.color_map.checker
---| lustre.color_map.stripes
---| lustre.color_map.image
---| lustre.color_map.yarn

---Any microsurface plugin table.
---@alias lustre.MicrosurfacePlugin
---| lustre.microsurface.flat
---| lustre.microsurface.grating
---| lustre.microsurface.gaussian
---| lustre.microsurface.fractal
---| lustre.microsurface.threads
---| lustre.microsurface.image

---What a scene file returns.
---@class lustre.Scene
---@field film? lustre.Film the image: size, samples per pixel, filter, output (default {} (512 × 384, 16 spp))
---@field camera? lustre.Camera the camera (default {} (at the origin, looking down −z))
---@field integrator? lustre.Integrator how light is transported (default { type = "path" })
---@field lights? lustre.Light[] the emitters (none: only area lights' shapes would glow, and there are none)
---@field materials? table<string, lustre.Material> named materials, referred to by the shapes' material keys
---@field shapes? lustre.Shape[] the geometry

---The image: size, samples per pixel, reconstruction filter, output file.
---@class lustre.Film
---@field width? integer image width in pixels; in [1, 32768] (default 512)
---@field height? integer image height in pixels; in [1, 32768] (default 384)
---@field spp? integer samples per pixel; in [1, 16777216] (default 16)
---@field filter? "box"|"tent" the pixel reconstruction filter (default "box")
---@field output? string the output image, .png (8-bit sRGB) or .exr (linear); default SCENE.png

---A perspective pinhole camera looking from origin at target.
---@class lustre.Camera
---@field type? "perspective" the camera model (default "perspective")
---@field origin? lustre.Vec3 the eye (default {0, 0, 0})
---@field target? lustre.Vec3 the point looked at (default {0, 0, -1})
---@field up? lustre.Vec3 the up direction (default {0, 1, 0})
---@field fov? number the field of view in degrees along fov_axis; in (0, 180) (default 40)
---@field fov_axis? "x"|"y"|"diagonal"|"smaller"|"larger" the image axis fov is measured along (default "x")

---What every entry of `shapes` takes besides its plugin's own parameters.
---@class lustre.ShapeKeys
---@field material? string|lustre.Material the surface's material: a name from materials, or a material table (default a grey lambert)
---@field tangent? number|lustre.Vec3|lustre.FrameMapPlugin|lustre.FrameFunction|lustre.LuaFrameMap tangent override: degrees about the normal, a world direction, or a frame map
---@field frame_map? lustre.FrameMapPlugin|lustre.FrameFunction|lustre.LuaFrameMap perturbs the shading frame (tangent and normal) over the surface
---@field to_world? lustre.ToWorldStep[]|lustre.ToWorldStep the shape's placement: steps applied to points in the order written (default {} (the identity))

---One step of a placement: exactly one of scale, rotate, translate, matrix, look_at.
---@class lustre.ToWorldStep
---@field scale? number|lustre.Vec3 scale by one factor or per axis
---@field rotate? number[] rotate about an axis through the origin; {ax, ay, az, degrees}
---@field translate? lustre.Vec3 move by a vector
---@field matrix? number[] an affine 4×4 matrix, row-major (last row 0 0 0 1); {m11, m12, …, m44}
---@field look_at? lustre.LookAt turn +z towards a target and move the origin there (Mitsuba 3's look_at)

---+z turns towards `target`, +y towards `up`, and the origin moves to `origin`.
---@class lustre.LookAt
---@field origin lustre.Vec3 where the local origin goes
---@field target lustre.Vec3 the point local +z looks at
---@field up? lustre.Vec3 the direction local +y leans towards (default {0, 1, 0})

---A frame map written in Lua, with its options (a bare function takes the defaults).
---@class lustre.LuaFrameMap
---@field fn lustre.FrameFunction the map: perturbed tangent and normal in the plain frame
---@field point? boolean the function also receives the hit point (x, y, z); such maps are always exact (default false)
---@field mode? "exact"|"bake" evaluate at every shading point, or sample once at load into a texture (default "bake" for Lua functions, "exact" for built-in maps)
---@field resolution? integer texels per side when the map is baked; in [1, 16384] (default 512)
---@field type? "lua" may say "lua"

---A rotation angle written in Lua, for `rotate`'s `angle`, with its options.
---@class lustre.LuaAngle
---@field fn lustre.AngleFunction the tangent's rotation in degrees at (u, v)
---@field mode? "bake"|"exact" sample once at load into a texture, or call Lua at every shading point (default "bake")
---@field resolution? integer texels per side when baked; in [1, 16384] (default 512)

---A weaving draft: threading with a tie-up and treadling, or with a liftplan.
---@class lustre.WeaveDraft
---@field threading (integer|integer[])[] per warp end, its shaft, a list of shafts or 0 (on no shaft)
---@field tieup? integer[][] per treadle, the shafts it moves (with treadling)
---@field treadling? (integer|integer[])[] per pick, its treadle, a list of treadles or 0 (with tieup)
---@field liftplan? integer[][] per pick, the shafts moved (instead of tieup and treadling)
---@field shed? "rising"|"sinking" whether the moved shafts rise or sink (default "rising")
---@field warp? lustre.WeaveYarns the warp's yarns
---@field weft? lustre.WeaveYarns the weft's yarns

---Yarn spacing and thickness, one number for all threads or one per thread.
---@class lustre.WeaveYarns
---@field spacing? number|number[] centre-to-centre distance of the threads (cell sizes); none: equal cells; > 0
---@field thickness? number|number[] yarn width in the spacing's unit (width = thickness / spacing); none: the map's width; > 0

---A color map written in Lua, with its options (a bare function takes the defaults).
---@class lustre.LuaColorMap
---@field fn lustre.ColorFunction the color at (u, v): r, g, b, a table {r, g, b} or one grey number
---@field mode? "exact"|"bake" evaluate at every shading point, or sample once at load into a texture (default "bake" for Lua functions, "exact" for built-in maps)
---@field resolution? integer texels per side when the map is baked; in [1, 16384] (default 512)
---@field type? "lua" may say "lua"

---A height function written in Lua, with its options (a bare function takes the defaults).
---@class lustre.LuaMicrosurface
---@field fn lustre.HeightFunction the height h(x, y) in µm of a point (x, y) of the patch, in µm
---@field check_periodic? boolean check that the function tiles the patch (equal heights on opposite seams) (default true)
---@field type? "lua" may say "lua"
---@field size? number the side of the periodic patch, in µm; > 0 (default 32)
---@field resolution? integer samples per side of the patch; in [4, 16384] (default a spacing of λ/4 for the shortest wavelength)
---@field check_spacing? boolean reject a grid spacing coarser than λ/4 for the shortest wavelength (default true)

---One period of finer geometry: its size, materials and shapes (z up = the macro normal, x = the macro tangent).
---@class lustre.MicrogeometryTile
---@field size number[] the period along the tile's x and y axes; {sx, sy}
---@field materials? table<string, lustre.Material> named materials, referred to by the tile's shapes
---@field shapes lustre.Shape[] the tile's geometry, as in a scene

---Material `lambert`: ideal diffuse reflector.
---@class lustre.material.lambert
---@field type "lambert" which plugin
---@field reflectance? lustre.ColorParam diffuse albedo; components in [0, 1] (default {0.5, 0.5, 0.5})

---Material `mirror`: smooth perfect conductor (a delta BRDF).
---@class lustre.material.mirror
---@field type "mirror" which plugin
---@field reflectance? lustre.ColorParam scale on the reflected radiance; components in [0, 1] (default {1, 1, 1})

---Material `microfacet`: rough perfect conductor (GGX or Beckmann).
---@class lustre.material.microfacet
---@field type "microfacet" which plugin
---@field reflectance? lustre.ColorParam scale on the reflected radiance; components in [0, 1] (default {1, 1, 1})
---@field distribution? "ggx"|"beckmann" the distribution of microfacet normals (default "ggx")
---@field alpha? number roughness along both axes (isotropic); in [0.0001, 1] (default 0.1)
---@field alpha_u? number roughness along the tangent (give alpha_u and alpha_v together, instead of alpha); in [0.0001, 1]
---@field alpha_v? number roughness along the binormal (give alpha_u and alpha_v together, instead of alpha); in [0.0001, 1]
---@field shadowing? "separable"|"correlated" the Smith masking-shadowing form (default "separable")

---Material `dielectric`: smooth dielectric interface (glass): Fresnel reflection and refraction, a delta BSDF.
---@class lustre.material.dielectric
---@field type "dielectric" which plugin
---@field int_ior? number index of refraction of the interior (behind the geometric normal); in [0.2, 10] (default 1.5)
---@field ior? number another name for int_ior (give one of the two); in [0.2, 10]
---@field ext_ior? number index of refraction of the exterior (the side the geometric normal points to); in [0.2, 10] (default 1)
---@field specular_reflectance? lustre.ColorParam scale on the reflected radiance (1 is physical); components in [0, 1] (default {1, 1, 1})
---@field specular_transmittance? lustre.ColorParam scale on the transmitted radiance (1 is physical); components in [0, 1] (default {1, 1, 1})

---Material `rough_dielectric`: rough dielectric interface (GGX or Beckmann): reflection and refraction.
---@class lustre.material.rough_dielectric
---@field type "rough_dielectric" which plugin
---@field distribution? "ggx"|"beckmann" the distribution of microfacet normals (default "ggx")
---@field alpha? number roughness along both axes (isotropic); in [0.0001, 1] (default 0.1)
---@field alpha_u? number roughness along the tangent (give alpha_u and alpha_v together, instead of alpha); in [0.0001, 1]
---@field alpha_v? number roughness along the binormal (give alpha_u and alpha_v together, instead of alpha); in [0.0001, 1]
---@field int_ior? number index of refraction of the interior (behind the geometric normal); in [0.2, 10] (default 1.5)
---@field ior? number another name for int_ior (give one of the two); in [0.2, 10]
---@field ext_ior? number index of refraction of the exterior (the side the geometric normal points to); in [0.2, 10] (default 1)
---@field specular_reflectance? lustre.ColorParam scale on the reflected radiance (1 is physical); components in [0, 1] (default {1, 1, 1})
---@field specular_transmittance? lustre.ColorParam scale on the transmitted radiance (1 is physical); components in [0, 1] (default {1, 1, 1})

---Material `phong_aniso`: Ashikhmin–Shirley anisotropic Phong: Schlick-Fresnel specular lobe over a diffuse base.
---@class lustre.material.phong_aniso
---@field type "phong_aniso" which plugin
---@field nu? number Phong exponent along the tangent (larger is sharper); in [0, 10000000] (default 100)
---@field nv? number Phong exponent along the binormal; in [0, 10000000] (default 100)
---@field rs? lustre.ColorParam specular reflectance at normal incidence (Schlick's R0); components in [0, 1] (default {0.05, 0.05, 0.05})
---@field rd? lustre.ColorParam diffuse reflectance; components in [0, 1] (default {0.5, 0.5, 0.5})

---Material `kirchhoff`: a lighting model computed from a microsurface (Kirchhoff integral), tabulated.
---@class lustre.material.kirchhoff
---@field type "kirchhoff" which plugin
---@field microsurface lustre.MicrosurfacePlugin|lustre.HeightFunction|lustre.LuaMicrosurface|string the height field the model is computed from (µm)
---@field conductor? boolean a perfect conductor (η → ∞, |R| = 1), the paper's model (default true unless ior is given)
---@field ior? number|number[] relative index of refraction; {n, k} is a complex index (a metal); in (0, 10000]
---@field fresnel? "unpolarized"|"kajiya" physical unpolarized reflectance or the paper's A1 (real ior only) (default "unpolarized")
---@field wavelengths? number|number[] 1 to 64 wavelengths in µm: one → grey, three → R, G, B, others through CIE 1931; in [0.1, 20] (default {0.65, 0.55, 0.45})
---@field spectral? integer this many wavelengths over 0.38–0.78 µm through CIE 1931 (instead of wavelengths); in [4, 64]
---@field incident? number[] incident directions tabulated: nodes in θ (0 to 89°) × in φ over the circle; {theta, phi} (default {12, 24})
---@field lobe? integer nodes per axis of each lobe, over s = wi_xy + wo_xy; in [8, 256] (default 48)
---@field symmetry? "auto"|"none"|"x"|"y"|"xy" mirror symmetries stored once: auto takes the microsurface's (default "auto")
---@field method? "auto"|"fft"|"geometric"|"quadrature" how the integral is computed: series, geometric optics or direct quadrature (default "auto")
---@field realizations? integer surface realizations averaged (random surfaces: removes speckle); in [1, 256] (default 1; for random surfaces 4, or 32 where every wavelength takes the rough limit)
---@field samples? integer incident directions per node side averaged; in [1, 8] (default 2)
---@field diffuse? lustre.ColorParam a Lambertian base under the microsurface (dyed fibres, paint); components in [0, 1] (default 0)

---Material `tabulated`: a custom lighting model: a Lua f(wi, wo) tabulated over hemisphere cells.
---@class lustre.material.tabulated
---@field type "tabulated" which plugin
---@field fn lustre.ModelFunction the model f(wi, wo) without the cosine, directions in the surface frame
---@field incident? number[] incident directions tabulated: nodes in θ (0 to 89°) × in φ over the circle; {theta, phi} (default {12, 24})
---@field lobe? integer nodes per axis of each lobe, over s = wi_xy + wo_xy; in [8, 256] (default 48)
---@field symmetry? "none"|"x"|"y"|"xy" mirror symmetries of the model, stored once (default "none")
---@field samples? integer evaluations per node side averaged (samples² calls per node); in [1, 8] (default 1)

---Material `measured`: a measured BRDF from an RGL .bsdf file (Dupuy & Jakob 2018).
---@class lustre.material.measured
---@field type "measured" which plugin
---@field filename string the RGL material file (.bsdf, RGB or spectral)

---Material `yarns`: a material for the warp, one for the weft and one for the gaps, by the yarn on top of a weave.
---@class lustre.material.yarns
---@field type "yarns" which plugin
---@field warp string|lustre.Material the warp ends' material (a name or a table)
---@field weft string|lustre.Material the picks' material (a name or a table)
---@field gap? string|lustre.Material what shows between the yarns; none: the weft's material
---@field pattern? "plain"|"twill"|"satin"|integer[][] which thread lies on top, cell by cell: a named pattern or rows of 0/1 (1 = warp) (default "plain")
---@field draft? string|lustre.WeaveDraft a weaving draft instead of a pattern: a WIF file or a draft table
---@field tiles? number|number[] pattern repeats per unit of u (a number: v follows, keeping the cells' shape) or {u, v}; > 0 (default 8)
---@field width? number thread width as a fraction of its cell; in [0.001, 1] (default 0.85, or the draft's thickness / spacing)

---Material `microgeometry`: a lighting model ray-traced from a periodic tile of finer geometry.
---@class lustre.material.microgeometry
---@field type "microgeometry" which plugin
---@field tile lustre.MicrogeometryTile one period of finer geometry: size, materials, shapes
---@field max_depth? integer most bounces of a path in the tile; in [1, 1024] (default 16)
---@field transmission? boolean keep the light passing through the tile (lit from both sides) instead of losing it (default false)
---@field incident? number[] incident directions tabulated: nodes in θ (0 to 89°) × in φ over the circle; {theta, phi} (default {10, 24})
---@field lobe? integer nodes per axis of each lobe, over s = wi_xy + wo_xy; in [8, 256] (default 32)
---@field samples? integer light paths traced per incident direction of the table; in [64, 16777216] (default 16384)
---@field symmetry? "none"|"x"|"y"|"xy" mirror symmetries of the tile (x → −x, y → −y), stored once (default "none")
---@field seed? integer seed of the light paths; in [0, 4294967295] (default 0)

---Shape `sphere`: analytic sphere (pole +z).
---@class lustre.shape.sphere: lustre.ShapeKeys
---@field type "sphere" which plugin
---@field center? lustre.Vec3 the centre, before to_world (default {0, 0, 0})
---@field radius? number the sphere's radius; > 0 (default 1)

---Shape `rectangle`: the square [-1,1]² in the xy plane, normal +z.
---@class lustre.shape.rectangle: lustre.ShapeKeys
---@field type "rectangle" which plugin

---Shape `mesh`: triangle mesh from an OBJ file.
---@class lustre.shape.mesh: lustre.ShapeKeys
---@field type "mesh" which plugin
---@field file? string the OBJ file (normals and uvs are taken from it); or give inline data
---@field positions? number[]|number[][] inline vertex positions: flat {x1, y1, z1, x2, …} or {{x, y, z}, …}
---@field indices? number[]|number[][] inline triangles as 0-based vertex indices: flat {i1, j1, k1, …} or {{i, j, k}, …}
---@field normals? number[]|number[][] inline per-vertex shading normals, flat or triples (default: flat shading)
---@field uvs? number[]|number[][] inline per-vertex uvs, flat or pairs (default: barycentrics)
---@field tangents? number[]|number[][] inline per-vertex tangents, flat or triples (default: from the uvs when needed)

---Shape `cylinder`: open cylinder (axis local +z from z = 0 to 1, or p0 to p1); tangent along the axis.
---@class lustre.shape.cylinder: lustre.ShapeKeys
---@field type "cylinder" which plugin
---@field radius? number the cylinder's radius; > 0 (default 1)
---@field p0? lustre.Vec3 the axis's start (with p1; default: the local origin)
---@field p1? lustre.Vec3 the axis's end (with p0; default: local {0, 0, 1})

---Shape `tube`: round or elliptical tube swept along a smooth curve (centripetal Catmull–Rom) or a polyline through points; tangent along the curve.
---@class lustre.shape.tube: lustre.ShapeKeys
---@field type "tube" which plugin
---@field points lustre.Vec3[] the points the tube's axis passes through, in the shape's frame
---@field radius? number|number[] the cross-section: a radius, or semi-axes {a, b} (a along up); > 0 (default 0.1)
---@field radii? (number|number[])[] one radius (or {a, b}) per point, instead of radius
---@field curve? "smooth"|"polyline" smooth (centripetal Catmull–Rom through the points) or polyline (mitred joints) (default "smooth")
---@field closed? boolean whether the curve returns to its first point (default false)
---@field up? lustre.Vec3 the direction of the section's a axis, projected perpendicular to the curve (default {0, 0, 1})
---@field sides? integer vertices around each ring; in [3, 1024] (default 24)
---@field steps? integer rings per span between consecutive points (smooth curves); in [1, 256] (default 8)

---Light `point`: isotropic point light (intensity in W/sr).
---@class lustre.light.point
---@field type "point" which plugin
---@field position? lustre.Vec3 where the light is (default {0, 0, 0})
---@field intensity? lustre.Color radiant intensity in W/sr (linear RGB); components ≥ 0 (default {1, 1, 1})

---Light `area`: one-sided area light on a rectangle or sphere.
---@class lustre.light.area
---@field type "area" which plugin
---@field shape lustre.Shape the emitting rectangle or sphere (it may carry a material)
---@field radiance? lustre.Color emitted radiance (linear RGB); components ≥ 0 (default {1, 1, 1})

---Light `constant`: uniform environment radiance.
---@class lustre.light.constant
---@field type "constant" which plugin
---@field radiance? lustre.Color emitted radiance (linear RGB); components ≥ 0 (default {1, 1, 1})

---Light `spot`: a point light with a cone (Mitsuba 3's spot), aimed by position and target.
---@class lustre.light.spot
---@field type "spot" which plugin
---@field position? lustre.Vec3 where the light is (with target)
---@field target? lustre.Vec3 the point the axis aims at
---@field up? lustre.Vec3 which way the light's local +y leans (with target) (default {0, 1, 0})
---@field to_world? lustre.ToWorldStep[]|lustre.ToWorldStep placement instead of position and target (the axis is local +z) (default none: at the origin, aimed along +z)
---@field intensity? lustre.Color radiant intensity on the axis in W/sr (linear RGB); components ≥ 0 (default {1, 1, 1})
---@field cutoff_angle? number half-angle of the cone, degrees: no light beyond; in (0, 90) (default 20)
---@field beam_width? number half-angle of full intensity, degrees (at most cutoff_angle); in (0, 90] (default ¾ of cutoff_angle)

---Light `directional`: parallel light from infinity (irradiance in W/m²).
---@class lustre.light.directional
---@field type "directional" which plugin
---@field direction? lustre.Vec3 the direction the light travels in (default {0, 0, 1})
---@field irradiance? lustre.Color irradiance on a surface facing the light, W/m² (linear RGB); components ≥ 0 (default {1, 1, 1})

---Light `envmap`: an environment map: radiance at infinity from a latitude–longitude image.
---@class lustre.light.envmap
---@field type "envmap" which plugin
---@field file string the image (PNG or EXR), latitude–longitude
---@field scale? number multiplies the radiance; in [0, 1000000000] (default 1)
---@field to_world? lustre.ToWorldStep[]|lustre.ToWorldStep rotation steps that turn the map (default none: +y up, as Mitsuba 3)

---Integrator `path`: unidirectional path tracing with next-event estimation and MIS.
---@class lustre.integrator.path
---@field type? "path" which plugin
---@field max_depth? integer longest path as in Mitsuba 3: 1 = emitters only, 2 = direct light, -1 = unbounded (not 0); in [-1, 1048576] (default -1)
---@field rr_depth? integer depth from which Russian roulette may end paths; in [1, 1048576] (default 5)
---@field strategy? "mis"|"brdf"|"light" direct-light sampling: both strategies by MIS, BRDF sampling only, light sampling only (default "mis")
---@field light_selection? "importance"|"tree"|"uniform" how next-event estimation picks a light: by its estimated irradiance at the point (with a uniform share) for up to 16 lights and by the light tree beyond, always by the light tree, or uniformly (default "importance")
---@field lod? "auto"|"off" level of detail by pixel footprint: color maps filtered over it and aggregate lighting models where it spans many cells of a periodic frame map; off: point-sample every map (default "auto")

---Integrator `direct`: Whitted-style direct lighting, recursing only through delta BRDFs.
---@class lustre.integrator.direct
---@field type? "direct" which plugin
---@field max_depth? integer longest specular chain, counted as for path (-1 = unbounded, not 0); in [-1, 1048576] (default 16)
---@field rr_depth? integer depth from which Russian roulette may end paths; in [1, 1048576] (default 5)
---@field strategy? "mis"|"brdf"|"light" direct-light sampling: both strategies by MIS, BRDF sampling only, light sampling only (default "mis")
---@field light_selection? "importance"|"tree"|"uniform" how next-event estimation picks a light: by its estimated irradiance at the point (with a uniform share) for up to 16 lights and by the light tree beyond, always by the light tree, or uniformly (default "importance")
---@field lod? "auto"|"off" level of detail by pixel footprint: color maps filtered over it and aggregate lighting models where it spans many cells of a periodic frame map; off: point-sample every map (default "auto")

---Frame map `stripes`: alternating tangent directions on stripes (the paper's Fig. 5).
---@class lustre.frame_map.stripes
---@field type "stripes" which plugin
---@field mode? "exact"|"bake" evaluate at every shading point, or sample once at load into a texture (default "bake" for Lua functions, "exact" for built-in maps)
---@field resolution? integer texels per side when the map is baked; in [1, 16384] (default 512)
---@field count? number stripes per unit of the parameter; > 0 (default 8)
---@field direction? "u"|"v" the parameter the stripes alternate along (default "u")
---@field angles? number[] tangent angle in degrees on even and odd stripes; {a, b} (default {0, 90})

---Frame map `rotate`: rotates the tangent by a constant or a mapped angle (an anisotropy-rotation map).
---@class lustre.frame_map.rotate
---@field type "rotate" which plugin
---@field mode? "exact"|"bake" evaluate at every shading point, or sample once at load into a texture (default "bake" for Lua functions, "exact" for built-in maps)
---@field resolution? integer texels per side when the map is baked; in [1, 16384] (default 512)
---@field angle? number|lustre.AngleFunction|lustre.LuaAngle|lustre.ColorParam rotation of the tangent towards the binormal, in degrees (a color map: red × scale); components ≥ 0 (default 0)
---@field scale? number degrees per unit of a color map's red channel (default 360)

---Frame map `weave`: woven threads: a warp/weft pattern or weaving draft (WIF or Lua), threads that bulge and cross over and under.
---@class lustre.frame_map.weave
---@field type "weave" which plugin
---@field mode? "exact"|"bake" evaluate at every shading point, or sample once at load into a texture (default "bake" for Lua functions, "exact" for built-in maps)
---@field resolution? integer texels per side when the map is baked; in [1, 16384] (default 512)
---@field pattern? "plain"|"twill"|"satin"|integer[][] which thread lies on top, cell by cell: a named pattern or rows of 0/1 (1 = warp) (default "plain")
---@field draft? string|lustre.WeaveDraft a weaving draft instead of a pattern: a WIF file or a draft table
---@field tiles? number|number[] pattern repeats per unit of u (a number: v follows, keeping the cells' shape) or {u, v}; > 0 (default 8)
---@field width? number thread width as a fraction of its cell; in [0.001, 1] (default 0.85, or the draft's thickness / spacing)
---@field bulge? number normal tilt in degrees at a thread's edge (its roundness); in [0, 89] (default 35)
---@field crossing? number tilt in degrees of a thread where it dives under; in [0, 60] (default 12)
---@field twist? number angle in degrees of the surface fibres to the yarn's axis (positive: a Z twist); in [-60, 60] (default 0)
---@field plies? integer strands per yarn: 2 or more show as round ridges inclined at the twist angle; in [1, 8] (default 1)

---Color map `checker`: a checkerboard of two colors over (u, v).
---@class lustre.color_map.checker
---@field type "checker" which plugin
---@field count? number|number[] squares per unit of u and of v; in (0, 1000000000] (default 8)
---@field a? lustre.Color the color of the square at the origin; components ≥ 0 (default {0.8, 0.8, 0.8})
---@field b? lustre.Color the other color; components ≥ 0 (default {0.2, 0.2, 0.2})

---Color map `stripes`: two colors on alternating stripes along u or v.
---@class lustre.color_map.stripes
---@field type "stripes" which plugin
---@field count? number stripes per unit of the parameter; > 0 (default 8)
---@field direction? "u"|"v" the parameter the stripes alternate along (default "u")
---@field a? lustre.Color the color of even stripes; components ≥ 0 (default {0.8, 0.8, 0.8})
---@field b? lustre.Color the color of odd stripes; components ≥ 0 (default {0.1, 0.1, 0.1})

---Color map `image`: a PNG or EXR image texture.
---@class lustre.color_map.image
---@field type "image" which plugin
---@field file string the image (PNG or EXR)
---@field srgb? boolean decode 8-bit values from sRGB to linear (false for PNGs that hold data) (default true for PNG)
---@field scale? number|number[] repetitions per unit of u and v; in (0, 1000000000] (default 1)
---@field wrap? "repeat"|"clamp" what lies outside [0, 1]² (default "repeat")
---@field filter? "bilinear"|"nearest" how texels are interpolated (default "bilinear")

---Color map `yarn`: the colour of the yarn on top under a weave: per warp end, per pick, and in the gaps.
---@class lustre.color_map.yarn
---@field type "yarn" which plugin
---@field pattern? "plain"|"twill"|"satin"|integer[][] which thread lies on top, cell by cell: a named pattern or rows of 0/1 (1 = warp) (default "plain")
---@field draft? string|lustre.WeaveDraft a weaving draft instead of a pattern: a WIF file or a draft table
---@field tiles? number|number[] pattern repeats per unit of u (a number: v follows, keeping the cells' shape) or {u, v}; > 0 (default 8)
---@field width? number thread width as a fraction of its cell; in [0.001, 1] (default 0.85, or the draft's thickness / spacing)
---@field warp? lustre.Color|lustre.Color[] colour of each warp end (a list is a colour order repeating over all ends); none: the draft's, else black; components in [0, 1]
---@field weft? lustre.Color|lustre.Color[] colour of each pick (a list is a colour order repeating over all picks); none: the draft's, else white; components in [0, 1]
---@field gap? lustre.Color colour between the yarns; none: the pick's; components in [0, 1]

---Microsurface `flat`: a perfectly flat patch.
---@class lustre.microsurface.flat
---@field type "flat" which plugin
---@field size? number the side of the periodic patch, in µm; > 0 (default 32)
---@field resolution? integer samples per side of the patch; in [4, 16384] (default a spacing of λ/4 for the shortest wavelength)
---@field check_spacing? boolean reject a grid spacing coarser than λ/4 for the shortest wavelength (default true)

---Microsurface `grating`: a sinusoidal grating h = a·cos(2π x′/period), optionally crossed.
---@class lustre.microsurface.grating
---@field type "grating" which plugin
---@field size? number the side of the periodic patch, in µm; > 0 (default 32)
---@field resolution? integer samples per side of the patch; in [4, 16384] (default a spacing of λ/4 for the shortest wavelength)
---@field check_spacing? boolean reject a grid spacing coarser than λ/4 for the shortest wavelength (default true)
---@field amplitude number a, the height amplitude in µm; > 0
---@field period number the grating period in µm; > 0
---@field angle? number direction of the wave vector from the tangent, in degrees (0: grooves across the tangent) (default 0)
---@field crossed? boolean add the same grating turned by 90° (default false)

---Microsurface `gaussian`: a Gaussian random surface with correlation σ² exp(−τ²/T²).
---@class lustre.microsurface.gaussian
---@field type "gaussian" which plugin
---@field size? number the side of the periodic patch, in µm; > 0 (default 32)
---@field resolution? integer samples per side of the patch; in [4, 16384] (default a spacing of λ/4 for the shortest wavelength)
---@field check_spacing? boolean reject a grid spacing coarser than λ/4 for the shortest wavelength (default true)
---@field sigma number σ, the rms height in µm; > 0
---@field correlation number|number[] T, the correlation length in µm, or {along the tangent, across it} (grooves); > 0
---@field seed? integer which realization (the surface is a deterministic function of the seed); in [0, 9007199254740992] (default 1)

---Microsurface `fractal`: a random surface with a 1/f^α power spectrum.
---@class lustre.microsurface.fractal
---@field type "fractal" which plugin
---@field size? number the side of the periodic patch, in µm; > 0 (default 32)
---@field resolution? integer samples per side of the patch; in [4, 16384] (default a spacing of λ/4 for the shortest wavelength)
---@field check_spacing? boolean reject a grid spacing coarser than λ/4 for the shortest wavelength (default true)
---@field rms number the rms height in µm; > 0
---@field alpha? number α, the exponent of the power spectrum S(f) ∝ |f|^−α; in (0, 6) (default 2)
---@field seed? integer which realization; in [0, 9007199254740992] (default 1)
---@field cutoff? number the shortest wavelength in the spectrum, µm (without it: the grid's Nyquist limit); > 0

---Microsurface `threads`: parallel cylindrical threads, or a plain weave of them (the paper's Fig. 6).
---@class lustre.microsurface.threads
---@field type "threads" which plugin
---@field size? number the side of the periodic patch, in µm; > 0 (default 32)
---@field resolution? integer samples per side of the patch; in [4, 16384] (default a spacing of λ/4 for the shortest wavelength)
---@field check_spacing? boolean reject a grid spacing coarser than λ/4 for the shortest wavelength (default true)
---@field radius number r, the thread radius in µm; > 0
---@field spacing number distance between neighbouring thread axes in µm (at least the radius); > 0
---@field woven? boolean a plain weave of warp and weft instead of parallel threads (default false)
---@field crimp? number rise of a woven thread over a crossing, in radii (woven = true only); in [0, 4] (default 1)

---Microsurface `image`: a PNG or EXR height map.
---@class lustre.microsurface.image
---@field type "image" which plugin
---@field size? number the side of the periodic patch, in µm; > 0 (default 32)
---@field resolution? integer samples per side of the patch; in [4, 16384] (default a spacing of λ/4 for the shortest wavelength)
---@field check_spacing? boolean reject a grid spacing coarser than λ/4 for the shortest wavelength (default true)
---@field file string the height map image (its red channel)
---@field height? number the height in µm of one unit of the red channel (default 1)

---One scene parameter: its default, range and meaning.
---@class lustre.SceneParam
---@field default number|boolean|string|number[] the value without --param; a given value must have its type (a list: its length)
---@field min? number the smallest value allowed (numbers and each entry of a list)
---@field max? number the largest value allowed
---@field doc? string what it means (shown by lustre params SCENE)

---The global `lustre` of scene scripts: the scene's own parameters.
---@class lustre.Lustre
lustre = {}

---Declares the scene's own parameters and returns their values (--param NAME=VALUE, a batch job's params, else the defaults).
---@param decls table<string, lustre.SceneParam> the parameters by name
---@return table<string, lustre.Data> values # each parameter's value, by name
function lustre.params(decls) end

---One render of a batch: a scene, overrides, film settings and the output's name.
---@class lustre.BatchJob
---@field scene string the scene file, relative to the batch script's folder
---@field set? table<string, lustre.Data> overrides { ["key.path"] = value } at any key path --set accepts, applied in key-path order (default {} (the scene as it is))
---@field params? table<string, lustre.Data> named values for templates, labels, the manifest and reports (default {})
---@field spp? integer samples per pixel; in [1, 16777216] (default the scene's film.spp)
---@field width? integer image width in pixels; in [1, 32768] (default the scene's film.width)
---@field height? integer image height in pixels; in [1, 32768] (default the scene's film.height)
---@field seed? integer seed of the sample streams; in [0, 9007199254740991] (default 0)
---@field name? string the job's name, a template (default "{scene}_{id}")
---@field label? string the caption in contact sheets, a template (default k=v for each parameter, else the name)
---@field output? string the image (.png: 8-bit sRGB, .exr: linear float), relative to the current folder; a template (default "{name}.png")

---A declared job, as batch.job, batch.sweep and batch.grid return it.
---@class lustre.BatchHandle
---@field id integer the job's id: its 0-based declaration order; ≥ 0
---@field name string the job's name, expanded
---@field label string the job's caption, expanded
---@field output string the job's image, expanded

---A contact sheet: the outputs of some jobs as labelled thumbnails in one PNG.
---@class lustre.BatchSheet
---@field output string the PNG to write, relative to the current folder
---@field jobs? (lustre.BatchHandle|integer)[] the cells' jobs: handles (from batch.job, batch.sweep, batch.grid) or ids (default every job)
---@field columns? integer cells per row; in [1, 1024] (default √n, rounded up)
---@field width? integer the thumbnails' width in pixels; in [1, 4096] (default the widest output, clamped to 96–192)
---@field title? string a title above the cells (none: no title)
---@field label? string each cell's caption, a template (default each job's label)

---A CSV file computed by a Lua function once every job of the batch is rendered.
---@class lustre.BatchReport
---@field output string the CSV file to write (.csv), relative to the current folder
---@field rows lustre.BatchRows gets one result table per job and returns a list of rows (tables of numbers, strings, booleans)
---@field columns? string[] the columns, in order (default every key used, sorted)

---One job as a report's rows function sees it: its description, status and measurements (as in the manifest).
---@class lustre.BatchResult
---@field id integer the job's id; ≥ 0
---@field name string the job's name
---@field label string the job's caption
---@field scene string the scene file
---@field set table<string, lustre.Data> the overrides by key path
---@field params table<string, lustre.Data> the job's named values
---@field output string the job's image
---@field status "rendered"|"up_to_date"|"failed"|"pending" what happened to the job
---@field seconds? table<string, number> timings by phase (load, build, render, total, …), once rendered
---@field samples? number camera samples taken, once rendered; ≥ 0

---The error of one output against another, in linear light.
---@class lustre.BatchErrors
---@field rmse number root-mean-square error; ≥ 0
---@field rel_rmse number RMSE relative to the reference's root mean square; ≥ 0
---@field mean_abs number mean absolute error; ≥ 0
---@field max_abs number largest absolute error; ≥ 0

---The global `batch` of batch scripts (`lustre batch SCRIPT.lua`, see docs/batch.md).
---@class lustre.Batch
---@field args table<string, number|boolean|string> the --arg KEY=VALUE values, read-only: numbers and true/false converted, else strings; an --arg the script never reads is an error
batch = {}

---Declares one job.
---@param job lustre.BatchJob the job's fields
---@return lustre.BatchHandle handle # the job's handle
function batch.job(job) end

---One job per value: the base job with the value set at the key path and recorded as a parameter.
---@param base lustre.BatchJob the job every value starts from
---@param key string the key path to set, as in a job's set (materials.steel.alpha_u)
---@param values lustre.Data[] the values, one job each (a non-empty list)
---@param param? string the parameter the value is recorded as (templates, labels, reports)
---@return lustre.BatchHandle[] handles # the jobs' handles, in order
function batch.sweep(base, key, values, param) end

---One job per combination of values, the first axis slowest.
---@param base lustre.BatchJob the job every combination starts from
---@param axes lustre.Data[][]|table<string, lustre.Data[]> the axes: { {"key.path", values [, param]}, … }, or { ["key.path"] = values } taken in key order
---@return lustre.BatchHandle[] handles # the jobs' handles, in order
function batch.grid(base, axes) end

---Declares a contact sheet, composed once all its cells are rendered.
---@param sheet lustre.BatchSheet the sheet's fields
function batch.sheet(sheet) end

---Declares a CSV report, run once every job is rendered (and printed).
---@param report lustre.BatchReport the report's fields
function batch.report(report) end

---Inside a report's rows: the error of job a's output against job b's (compare .exr outputs; PNGs are 8-bit).
---@param a lustre.BatchHandle|integer the job compared: a handle, a result or an id
---@param b lustre.BatchHandle|integer the reference job: a handle, a result or an id
---@return lustre.BatchErrors errors # the errors
function batch.compare(a, b) end

---Where the manifest goes (default SCRIPT.manifest.json in the current folder).
---@param path string the manifest file (.json), relative to the current folder
function batch.manifest(path) end

---N evenly spaced values from a to b, ends included.
---@param a number the first value
---@param b number the last value
---@param n integer how many values
---@return number[] values # the values
function batch.range(a, b, n) end

---N geometrically spaced values from a to b, ends included.
---@param a number the first value
---@param b number the last value
---@param n integer how many values
---@return number[] values # the values
function batch.logrange(a, b, n) end

