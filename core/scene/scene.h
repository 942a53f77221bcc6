#pragma once
/// The render scene: what extraction (core/scene/extract.h) makes of an OSG graph,
/// flattened for the tracer. World-space triangles with per-vertex attributes,
/// one material per triangle, lights in world space, the camera, the
/// background, and for every triangle the drawable (by index and node path
/// name) and primitive it came from. Plain data: no OSG type, so the tracer
/// and its headers compile without OSG. The OSG objects those indices stand
/// for (drawables, node paths, the root) live beside it in a
/// SceneGraphBinding (core/scene/scene_graph_map.h).
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/base/shared_array.h"
#include "core/base/vec.h"
#include "core/texture/texture.h"

namespace specula {

/// Which material component the geometry colour replaces (osg::Material::ColorMode).
enum class ColorMode { Off, Ambient, Diffuse, Specular, Emission, AmbientAndDiffuse };
enum class TexEnvMode { Modulate, Decal, Blend, Replace, Add };

struct MaterialSide {
    Vec4 emission{0, 0, 0, 1};
    Vec4 ambient{0.2f, 0.2f, 0.2f, 1};
    Vec4 diffuse{0.8f, 0.8f, 0.8f, 1};
    Vec4 specular{0, 0, 0, 1};
    float shininess = 0;
};

/// GL's per-fragment state beyond lighting and texturing (docs/rendering-model.md,
/// "Transparency", "Alpha test", "Culling and flat shading", "Fog"), with GL's defaults.
enum class BlendFactor {
    Zero,
    One,
    SrcColor,
    OneMinusSrcColor,
    DstColor,
    OneMinusDstColor,
    SrcAlpha,
    OneMinusSrcAlpha,
    DstAlpha,
    OneMinusDstAlpha,
    ConstantColor,
    OneMinusConstantColor,
    ConstantAlpha,
    OneMinusConstantAlpha,
    SrcAlphaSaturate
};
enum class BlendEquation { Add, Subtract, ReverseSubtract, Min, Max };
struct BlendState {
    bool enabled = false;  // GL_BLEND
    BlendFactor srcRGB = BlendFactor::One, dstRGB = BlendFactor::Zero;
    BlendFactor srcAlpha = BlendFactor::One, dstAlpha = BlendFactor::Zero;
    BlendEquation eqRGB = BlendEquation::Add, eqAlpha = BlendEquation::Add;
    Vec4 color{0, 0, 0, 0};  // BlendColor
};
enum class AlphaCompare { Never, Less, Equal, LEqual, Greater, NotEqual, GEqual, Always };
struct AlphaTest {
    bool enabled = false;  // GL_ALPHA_TEST, kept only where the test can fail (extraction decides)
    AlphaCompare func = AlphaCompare::Always;
    float ref = 0;  // clamped to [0, 1]
    /// Whether fragment alpha `a` passes (GL's AlphaFunc compare).
    bool passes(float a) const {
        switch (func) {
            case AlphaCompare::Never:
                return false;
            case AlphaCompare::Less:
                return a < ref;
            case AlphaCompare::Equal:
                return a == ref;
            case AlphaCompare::LEqual:
                return a <= ref;
            case AlphaCompare::Greater:
                return a > ref;
            case AlphaCompare::NotEqual:
                return a != ref;
            case AlphaCompare::GEqual:
                return a >= ref;
            case AlphaCompare::Always:
                return true;
        }
        return true;
    }
};
enum class CullMode { None, Front, Back, FrontAndBack };
enum class FogMode { Linear, Exp, Exp2 };
struct FogState {
    bool enabled = false;  // GL_FOG
    FogMode mode = FogMode::Exp;
    float density = 1, start = 0, end = 1;
    Vec3 color{0, 0, 0};
};

/// How GL sizes the normal it lights with (GL_NORMALIZE, GL_RESCALE_NORMAL; both
/// off by default): as transformed into eye space, its length scaling the diffuse
/// and specular terms; normalized; or rescaled by the modelview's uniform scale.
enum class NormalSizing { Transformed, Normalized, Rescaled };

/// Everything the shading of one triangle depends on besides its vertices:
/// the inherited GL state (Material, LightModel, GL_LIGHTING, GL_LIGHTi,
/// texture unit 0 and TexEnv) and the `Photorealism: Material.*` flags.
struct Material {
    MaterialSide front, back;
    ColorMode colorMode = ColorMode::AmbientAndDiffuse;
    bool lighting = true;
    bool twoSided = false;
    bool separateSpecular = false;
    bool localViewer = false;  // LightModel GL_LIGHT_MODEL_LOCAL_VIEWER (GL's default: infinite)
    Vec4 globalAmbient{0.1f, 0.1f, 0.1f, 1};
    uint32_t lightMask = 1;  // bit i: GL_LIGHTi is enabled for this state
    NormalSizing normals = NormalSizing::Transformed;

    // Photorealism flags (docs/rendering-model.md, section 2).
    Vec3 reflective{0, 0, 0};
    bool castShadow = true;
    float refractiveIndex = 0;  // 0: not a dielectric
    Vec3 transmissive{0, 0, 0};

    int texture = -1;  // index into RenderScene::textures, -1: untextured
    TexEnvMode texEnv = TexEnvMode::Modulate;
    Vec4 texEnvColor{0, 0, 0, 0};

    bool isMirror() const { return reflective.x > 0 || reflective.y > 0 || reflective.z > 0; }

    /// Texturing beyond one plain 2D unit (texgen, TexMat, cube maps, more
    /// units, TexEnvCombine): RenderScene::texUnits[firstUnit, +unitCount),
    /// in unit order; `texture` is then -1. unitCount 0: the one-unit path above.
    uint32_t firstUnit = 0;
    uint8_t unitCount = 0;

    // Fixed-function fragment state (GL defaults: all off).
    BlendState blend;
    AlphaTest alphaTest;
    CullMode cull = CullMode::None;  // GL_CULL_FACE with CullFace's mode; camera rays only
    bool frontFaceCW = false;        // FrontFace CLOCKWISE: the front side is the one Ng points away from
    bool flat = false;               // ShadeModel FLAT: RenderScene::flatNormals/flatColors of the triangle
    FogState fog;
    /// Candidate hits on this material go through the accelerator's hit filter.
    bool filtered() const { return alphaTest.enabled || cull != CullMode::None; }
};

/// Where a texture unit's (s, t, r, q) come from (GL's texgen modes, or a
/// texture coordinate array). docs/rendering-model.md, section 6.
enum class TexCoordSource : uint8_t { Array, ObjectLinear, EyeLinear, SphereMap, NormalMap, ReflectionMap };

/// One argument of a TexEnvCombine function: its source and operand.
enum class CombineSource : uint8_t { Texture, Constant, Primary, Previous, Texture0 /* + n: TEXTUREn */ };
enum class CombineOperand : uint8_t { SrcColor, OneMinusSrcColor, SrcAlpha, OneMinusSrcAlpha };
enum class CombineFunc : uint8_t { Replace, Modulate, Add, AddSigned, Interpolate, Subtract, Dot3Rgb, Dot3Rgba };

struct CombineArg {
    uint8_t source = uint8_t(CombineSource::Texture);  // CombineSource, or Texture0 + n
    CombineOperand operand = CombineOperand::SrcColor;
};

/// GL 2.1's COMBINE texture environment (table 3.24 and 3.25).
struct TexCombine {
    CombineFunc rgb = CombineFunc::Modulate, alpha = CombineFunc::Modulate;
    CombineArg rgbArg[3], alphaArg[3];
    float rgbScale = 1, alphaScale = 1;
};

/// One enabled texture unit of a material with Material::unitCount > 0.
struct TexUnit {
    uint8_t unit = 0;      // GL texture unit number
    bool cube = false;     // a TextureCubeMap: textures texture .. texture+5 are its faces +X -X +Y -Y +Z -Z
    bool combine = false;  // TexEnv COMBINE (`comb`), else `env`
    bool hasTexMat = false;
    int texture = -1;  // index into RenderScene::textures
    TexCoordSource source[4] = {TexCoordSource::Array, TexCoordSource::Array, TexCoordSource::Array,
                                TexCoordSource::Array};  // s, t, r, q
    /// osg::TexMat, row-major as OSG stores it (row vector times matrix),
    /// applied at the hit for view-dependent units; for the others it is
    /// already in RenderScene::texCoords (and hasTexMat is false).
    float texMat[16] = {};
    TexEnvMode env = TexEnvMode::Modulate;
    Vec4 envColor{0, 0, 0, 0};
    TexCombine comb;
    /// Generated coordinates that depend on the view: computed per hit.
    bool viewDependent() const {
        for (auto s : source)
            if (s == TexCoordSource::SphereMap || s == TexCoordSource::NormalMap || s == TexCoordSource::ReflectionMap)
                return true;
        return false;
    }
};

struct Light {
    std::string name;  // node path of the LightSource, or "headlight"
    int lightNum = 0;  // GL light number
    bool headlight = false;
    bool directional = false;
    Vec3 position;                 // world space (positional lights)
    Vec3 direction;                // world space, unit, towards the light (directional lights)
    Vec3 spotDirection{0, 0, -1};  // world space, unit
    float spotExponent = 0;
    float spotCutoff = 180;  // degrees; 180 = no spot
    float cosSpotCutoff = -1;
    float constantAttenuation = 1, linearAttenuation = 0, quadraticAttenuation = 0;
    Vec4 ambient{0, 0, 0, 1}, diffuse{1, 1, 1, 1}, specular{1, 1, 1, 1};
    bool isSpot() const { return spotCutoff != 180.f; }
    bool isAttenuated() const {
        return !directional && (constantAttenuation != 1.f || linearAttenuation != 0.f || quadraticAttenuation != 0.f);
    }
};

struct CameraDef {
    Vec3 eye{0, -10, 0}, center{0, 0, 0}, up{0, 0, 1};
    float fovyDeg = 30;
};

class NodePathTable;

/// One osg::Drawable as extracted (its OSG object and node path: the
/// SceneGraphBinding entry of the same index).
struct DrawableRecord {
    /// "root/room/floor[Geometry]": the node names along the path, root
    /// first, joined by '/' (made from `paths`, not stored per record).
    std::string pathString() const;
    /// End of each node's name in pathString(), root first (names may hold '/').
    std::vector<uint32_t> nameEnds() const;
    uint32_t firstTriangle = 0, triangleCount = 0;
    uint32_t material = 0;
    /// Points and line segments of the drawable: records firstWide ..
    /// firstWide + wideCount - 1 of RenderScene::triangles (all such
    /// records follow every triangle; see WidePrimitive).
    uint32_t firstWide = 0, wideCount = 0;
    /// The node names along the path, root first ("[Class]" where unnamed).
    std::vector<std::string> pathNames() const;
    /// RenderScene::instances index when this path traces a prototype
    /// (triangleCount is then 0), else kNotInstanced.
    static constexpr uint32_t kNotInstanced = ~0u;
    uint32_t instance = kNotInstanced;
    /// The node path: entry `path` of the table `paths` points at, which is
    /// RenderScene::nodePaths of the scene holding the record (shared by its
    /// copies and kept alive by them). Null: no path ("").
    uint32_t path = ~0u;
    const NodePathTable* paths = nullptr;
};

/// Where one render triangle came from.
struct TriangleSource {
    uint32_t drawable = 0;        // index into RenderScene::drawables
    uint32_t primitiveSet = 0;    // index of the osg::PrimitiveSet in its geometry
    uint32_t primitiveIndex = 0;  // triangle ordinal within the drawable
};

struct SceneFeatures {
    bool textures = false, spotLights = false, attenuatedLights = false, directionalLights = false, mirrors = false,
         dielectrics = false, vertexColors = false, twoSidedLighting = false, unlitGeometry = false,
         nonCastingShadows = false, computedNormals = false, headlight = false;
    /// Some vertex normal GL lights at a length other than 1 (docs/rendering-model.md,
    /// "Normal lengths"): RenderScene::normals then hold that length.
    bool scaledNormals = false;
    bool texGen = false, multiTexture = false, cubeMaps = false, texCombine = false;
    bool blending = false, alphaTest = false, faceCulling = false, flatShading = false, fog = false;
    bool pointsLines = false;               // GL_POINTS or GL_LINE* primitives (RenderScene::widePrims)
    std::vector<std::string> list() const;  // the names of the features present
};

/// A GL point or line segment, traced through Embree's point and curve
/// primitives (docs/rendering-model.md, "Points and lines"). Each also has
/// a record in RenderScene::triangles (indices a, b, b for a segment,
/// a, a, a for a point) so material, source and vertex attributes are read
/// as a triangle's: barycentric u is the position along the segment. These
/// records come after every triangle: widePrims[k] is record
/// triangleCount() + k, so `t < triangleCount()` walks the triangles only.
struct WidePrimitive {
    /// World radius at vertex a and b: half of GL's pixel width (Point size,
    /// LineWidth) at the camera's view depth there.
    float radius[2] = {0, 0};
    bool point = false;   // GL_POINTS (else a segment of LINES, LINE_STRIP, LINE_LOOP)
    bool square = false;  // a point without GL_POINT_SMOOTH: GL's screen-aligned square
};

/// Something in the graph the tracer does not draw as GL does, named so it
/// is never dropped silently (core/scene/not_traced.h has the kinds).
struct NotTraced {
    std::string kind;  // "glsl-program", "osgtext", ...
    std::string path;  // node path, as DrawableRecord::pathString
};

/// One osg::Geometry reached by several node paths, extracted once in its
/// own (object) coordinates and traced through instances
/// (docs/rendering-model.md, "Instances"): triangles firstTriangle ..
/// +triangleCount of RenderScene::protoTriangles, whose indices point into
/// the proto* vertex arrays.
struct Prototype {
    uint32_t firstTriangle = 0, triangleCount = 0;
    uint32_t firstVertex = 0, vertexCount = 0;
    bool colored = false;     // protoColors hold the geometry's colours, else InstanceRecord::color
    bool unitNormals = true;  // every file normal is of unit length (instanceNormalsUnit)
};

/// Prototype triangles firstTriangle .. up to the next run's came from
/// primitive set `primitiveSet` of their geometry (RenderScene::protoSetRuns).
struct ProtoSetRun {
    uint32_t firstTriangle = 0, primitiveSet = 0;
};

/// An instance's local-to-world matrix as OSG computes it (row-major, row
/// vector times matrix) without its last column, which is (0, 0, 0, 1) for
/// every instance (extraction flattens paths with projective matrices):
/// element 3 * row + col is OSG's _mat[row][col], rows 0-2 the linear part,
/// row 3 the translation. Also Embree's FLOAT3X4_COLUMN_MAJOR layout.
using AffineMatrix = std::array<double, 12>;

/// One node path to a prototype: the linear part of the inverse of its
/// local-to-world matrix (all flattening reads of the inverse: it transposes
/// it for normals), its own drawable record and material. Its matrix is
/// RenderScene::instanceMatrix(i).
struct InstanceRecord {
    uint32_t prototype = 0;
    uint32_t drawable = 0;  // RenderScene::drawables
    uint32_t material = 0;
    Vec4 color{1, 1, 1, 1};  // GL's current colour, for prototypes without colours
    /// osg::Matrixd::inverse of the local-to-world matrix, rows 0-2 and
    /// columns 0-2: element 3 * row + col.
    double inverse[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
};

struct RenderScene {
    std::string sourceFile;

    // Per-vertex attributes, all the same length.
    std::vector<Vec3> positions;
    std::vector<Vec3> normals;
    std::vector<Vec2> uvs;
    std::vector<Vec4> colors;
    // Per-triangle data.
    std::vector<std::array<uint32_t, 3>> triangles;
    std::vector<uint32_t> triangleMaterial;
    std::vector<TriangleSource> triangleSource;

    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<Light> lights;
    std::vector<DrawableRecord> drawables;
    /// The scene frame: every position here (vertices, lights, camera,
    /// bound) is world minus `origin`, computed in double before rounding to
    /// float. `origin` is the world origin unless the scene lies far from it
    /// (see extractScene), so a scene at 1e7 traces as precisely as at 0.
    Vec3d origin;
    CameraDef camera;
    Vec3 background{0.2f, 0.2f, 0.4f};
    Vec3 boundCenter;
    float boundRadius = 0;
    SceneFeatures features;
    size_t nodeCount = 0;
    /// The units of materials with unitCount > 0 (Material::firstUnit).
    std::vector<TexUnit> texUnits;
    /// texCoords[u]: per vertex, the (s, t, r, q) unit u of its material
    /// reads, with OBJECT/EYE_LINEAR texgen and the TexMat of units that are
    /// not view-dependent already applied (both are linear in the vertex, so
    /// interpolating them is exact). Filled only for units some material
    /// with unitCount > 0 uses (else empty).
    std::vector<std::vector<Vec4>> texCoords;
    /// The provoking vertex's normal and colour per triangle, for flat-shaded
    /// materials (GL's rule, docs/rendering-model.md); empty unless the scene has
    /// one, and then at least as long as the last flat triangle's index.
    std::vector<Vec3> flatNormals;
    std::vector<Vec4> flatColors;
    /// Which of the triangle's three vertices is the provoking one (0-2), where
    /// per-vertex lighting (--lighting vertex) lights a flat triangle.
    std::vector<uint8_t> flatCorners;

    size_t triangleCount() const { return triangles.size() - widePrims.size(); }
    /// World coordinates of a scene-frame point, and back.
    Vec3d toWorld(Vec3 p) const { return Vec3d(p) + origin; }
    Vec3 toScene(Vec3d world) const { return (world - origin).toFloat(); }
    /// Geometric normal of triangle `tri`: (v1 - v0) x (v2 - v0), not normalised.
    Vec3 geometricNormal(uint32_t tri) const {
        const auto& t = triangles[tri];
        return cross(positions[t[1]] - positions[t[0]], positions[t[2]] - positions[t[0]]);
    }

    /// Points and line segments, record triangleCount() + k each.
    std::vector<WidePrimitive> widePrims;
    /// What is in the graph but not traced as GL draws it, in graph order.
    std::vector<NotTraced> notTraced;
    bool isWide(uint32_t tri) const { return tri >= triangleCount(); }

    /// Instancing (docs/rendering-model.md, "Instances"): extraction asked to
    /// instance (ExtractOptions::instancing), so hits are refined by one
    /// formula whether flat or instanced (core/scene/instancing.h).
    bool instancing = false;
    std::vector<Prototype> prototypes;
    std::vector<InstanceRecord> instances;
    /// Prototype vertices in object coordinates: positions as extraction
    /// reads them (double), the file's normals untransformed, uvs, colours.
    /// protoPositions and protoTriangles are shared (copy on write) with the
    /// scene's copies and the Embree accelerators built over it, which read
    /// them to refine hits and give the indices to Embree as they are.
    SharedArray<Vec3d> protoPositions;
    std::vector<Vec3> protoNormals;
    std::vector<Vec2> protoUvs;
    std::vector<Vec4> protoColors;
    SharedArray<std::array<uint32_t, 3>> protoTriangles;
    /// Where prototype triangles came from, without a record per triangle:
    /// their ordinal in the prototype is the primitive index, and a run of
    /// consecutive triangles from one primitive set starts at each entry
    /// (ascending firstTriangle); the drawable is the instance's (hitSource).
    std::vector<ProtoSetRun> protoSetRuns;
    /// instanceToWorld[i]: instance i's local-to-world matrix. Immutable and
    /// shared: copies of the scene and the Embree accelerators built over it
    /// hold the same array (so no accelerator copies the matrices), and
    /// whoever changes a matrix (moveInstances) makes a new array. Null when
    /// there are no instances.
    std::shared_ptr<const std::vector<AffineMatrix>> instanceToWorld;
    const double* instanceMatrix(uint32_t i) const { return (*instanceToWorld)[i].data(); }
    /// The node paths the drawable records name (DrawableRecord::paths),
    /// immutable and shared by the scene's copies. Null when no record has a path.
    std::shared_ptr<const NodePathTable> nodePaths;
};

/// The node paths of a scene's drawables, each stored once as a trie: an
/// entry is (parent entry, name), names are kept once each, so the paths of
/// 10,000 copies under one group share their prefix and each copy adds
/// three entries and its transform's name (docs/performance.md, "Memory per
/// unique triangle"). Built by extraction, then immutable.
class NodePathTable {
public:
    static constexpr uint32_t kTop = ~0u;  // the parent of a path's first node
    NodePathTable();
    ~NodePathTable();
    NodePathTable(const NodePathTable& other);
    NodePathTable& operator=(const NodePathTable& other);

    /// The entry of `name` below `parent` (kTop: a path's first node), added when new.
    uint32_t child(uint32_t parent, const std::string& name);
    /// The path of `entry` as DrawableRecord::pathString, with the names' ends.
    std::string pathString(uint32_t entry, std::vector<uint32_t>* nameEnds = nullptr) const;
    std::vector<std::string> names(uint32_t entry) const;
    size_t entryCount() const { return m_entries.size(); }
    size_t nameCount() const { return m_nameEnd.size(); }
    /// Drops the lookup child() builds and every spare capacity: what is
    /// left is bytes(). child() still works after (and rebuilds the lookup).
    void seal();
    /// The entries (8 bytes each), the names' characters and their ends.
    uint64_t bytes() const;

private:
    struct Entry {
        uint32_t parent = kTop, name = 0;
    };
    std::vector<Entry> m_entries;
    std::string m_chars;              // every name once, back to back
    std::vector<uint32_t> m_nameEnd;  // name i: m_chars[i ? m_nameEnd[i - 1] : 0, m_nameEnd[i])
    struct Lookup;
    std::unique_ptr<Lookup> m_lookup;  // while building
};

}  // namespace specula
