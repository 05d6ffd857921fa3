"""Column layout of every table the numba kernels read by column, in one place.

`build` writes the tables through these names and the kernels read them through the
same names; numba freezes module-level ints into the compiled code, so a named column
costs what a literal did. A field of several columns (colours, points) names its first
column; its others follow it (``MAT_COLOR + c``, c in 0..2).
"""

__all__ = [
    "MAT_COLOR", "MAT_DIFFUSE", "MAT_SPECULAR", "MAT_SHININESS", "MAT_REFLECTION",
    "MAT_METALLIC", "MAT_TRANSMISSION", "MAT_IOR", "MAT_AMBIENT", "MAT_EMISSION",
    "MAT_ROUGHNESS",
    "MATERIAL_WIDTH",
    "LIGHT_KIND", "LIGHT_POS", "LIGHT_EDGE1", "LIGHT_EDGE2", "LIGHT_RGB", "LIGHT_RADIUS",
    "LIGHT_SAMPLES", "LIGHT_AREA", "LIGHT_FIRST", "LIGHT_COUNT", "LIGHT_AXIS",
    "LIGHT_COS_RADIUS", "LIGHT_COS_FALLOFF", "LIGHT_TIGHTNESS", "LIGHT_SOLID_ANGLE",
    "LIGHT_WIDTH",
    "LIGHT_POINT", "LIGHT_DIRECTIONAL", "LIGHT_SPHERE", "LIGHT_RECT", "LIGHT_MESH", "LIGHT_ENV",
    "LIGHT_SPOT",
    "TRI_V0", "TRI_EDGE1", "TRI_EDGE2", "TRI_CDF", "TRI_WIDTH",
    "PROXY_LO", "PROXY_HI", "PROXY_SKIP", "PROXY_FIRST", "PROXY_COUNT",
    "VTX_POS", "VTX_NORMAL", "VTX_UV", "VERTEX_WIDTH",
    "DIM_PIXEL", "DIM_INTEGRATOR", "DIM_STRIDE",
    "DIM_PATH_LIGHT", "DIM_PATH_LIGHT_POINT", "DIM_PATH_LOBE", "DIM_PATH_FRESNEL",
    "DIM_PATH_DIRECTION", "DIM_PATH_ROULETTE", "LIGHT_SHAPE_SPHERE", "LIGHT_PROXY",
    "LIGHT_OBJECT",
]

# -- material table: one row per object (build.BuiltScene.materials) ---------------------
MAT_COLOR = 0  # albedo r, g, b (3 columns)
MAT_DIFFUSE = 3
MAT_SPECULAR = 4  # Blinn-Phong highlight strength
MAT_SHININESS = 5
MAT_REFLECTION = 6  # mirror reflectance
MAT_METALLIC = 7  # 1.0 or 0.0: reflection tinted by the albedo
MAT_TRANSMISSION = 8  # Fresnel-weighted refraction; also how much shadow rays pass
MAT_IOR = 9
MAT_AMBIENT = 10  # scales the scene's ambient light
MAT_EMISSION = 11  # emitted r, g, b (3 columns)
MAT_ROUGHNESS = 14  # path integrator: GGX alpha = roughness^2 of coat, conductor, glass
MATERIAL_WIDTH = 15

# -- light table: one row per light (build.BuiltScene.lights) ----------------------------
LIGHT_KIND = 0  # one of the LIGHT_* kinds below, as a float
LIGHT_POS = 1  # point, spot: position; directional: direction travelled; sphere: centre;
#                rect: corner (3 columns)
LIGHT_EDGE1 = 4  # rect: the two edges from the corner (3 columns each)
LIGHT_EDGE2 = 7
LIGHT_RGB = 10  # colour * intensity (3 columns); mesh: emitted radiance; environment:
#                its mean radiance (for the power by which lights are picked)
LIGHT_RADIUS = 13  # sphere
LIGHT_SAMPLES = 14  # shadow rays per shading point: 1 for point and directional lights
LIGHT_AREA = 15  # mesh, proxy: total area of its triangles
LIGHT_FIRST = 16  # mesh, proxy: its first row in the emitter triangle table
LIGHT_COUNT = 17  # mesh, proxy: its number of triangles
LIGHT_AXIS = 18  # spot: unit direction it points along (3 columns)
LIGHT_COS_RADIUS = 21  # spot: cos of the full-intensity half-angle
LIGHT_COS_FALLOFF = 22  # spot: cos of the zero-intensity half-angle
LIGHT_TIGHTNESS = 23  # spot: POV-Ray's exponent of cos(angle from the axis)
LIGHT_SOLID_ANGLE = 24  # spot: its profile integrated over the sphere (power = I x this);
#                proxy: pi A for a closed emitter, 2 pi A for an open one (power = L x this)
LIGHT_OBJECT = 25  # proxy: the object id of the emitter its shadow rays must reach
LIGHT_WIDTH = 26

LIGHT_POINT = 0
LIGHT_DIRECTIONAL = 1
LIGHT_SPHERE = 2
LIGHT_RECT = 3
LIGHT_MESH = 4  # an emissive mesh (build.BuiltScene.emitters): the path integrator's
LIGHT_ENV = 5  # the environment map (build.BuiltScene.emitters): the path integrator's
LIGHT_SPOT = 6  # a point light limited to a cone (scene.lights.SpotLight)
LIGHT_SHAPE_SPHERE = 7  # an emissive exact sphere (build.BuiltScene.emitters; centre,
#                radius, radiance as LIGHT_POS, LIGHT_RADIUS, LIGHT_RGB): the path integrator's
LIGHT_PROXY = 8  # an emissive exact shape or implicit surface sampled by area on a proxy
#                mesh containing it (`proxies`, `emitter_kernels`): the path integrator's

# -- emitter triangle table: one row per triangle of an emissive mesh ---------------------
TRI_V0 = 0  # world-space corner (3 columns)
TRI_EDGE1 = 3  # the edges from it (3 columns each)
TRI_EDGE2 = 6
TRI_CDF = 9  # share of its mesh's area in the mesh's triangles up to this one
TRI_WIDTH = 10
# a proxy light's rows (LIGHT_PROXY): its triangles, then the nodes of a BVH over them in
# depth-first order, the first node (the root) right after the last triangle
PROXY_LO = 0  # node box lo (3 columns)
PROXY_HI = 3  # node box hi (3 columns)
PROXY_SKIP = 6  # row of the node after this one's subtree (the root's: the end)
PROXY_FIRST = 7  # leaf: its first triangle's row; interior: -1
PROXY_COUNT = 8  # leaf: its number of triangles; interior: 0

# -- vertex table of the mesh accelerator: one 64-byte row per vertex --------------------
VTX_POS = 0  # x, y, z (3 columns)
VTX_NORMAL = 3  # shading normal (3 columns)
VTX_UV = 6  # u, v (2 columns)
VERTEX_WIDTH = 8

# -- random-number dimensions (rng.uniform's last coordinate) ----------------------------
DIM_PIXEL = 0  # the camera's jitter within the pixel: 2 dimensions
DIM_INTEGRATOR = 2  # an integrator's first dimension of each bounce
DIM_STRIDE = 4096  # dimensions per bounce: bounce b draws from b * DIM_STRIDE + ...

# -- the path integrator's dimensions within a bounce: pairs (2q, 2q + 1) from DIM_PIXEL on
# are the 2D points of `sampler.SOBOL`, so each 2D decision takes one pair and two 1D
# decisions share one (DIM_PIXEL and DIM_INTEGRATOR are even, as is DIM_STRIDE)
DIM_PATH_LIGHT_POINT = DIM_INTEGRATOR  # the point or direction on the light: a pair
DIM_PATH_DIRECTION = DIM_INTEGRATOR + 2  # the lobe's direction: a pair
DIM_PATH_LIGHT = DIM_INTEGRATOR + 4  # which light next-event estimation samples (pair x)
DIM_PATH_ROULETTE = DIM_INTEGRATOR + 5  # Russian roulette (pair y)
DIM_PATH_LOBE = DIM_INTEGRATOR + 6  # which BSDF lobe (pair x)
DIM_PATH_FRESNEL = DIM_INTEGRATOR + 7  # coat / dielectric: reflect or not (pair y)
