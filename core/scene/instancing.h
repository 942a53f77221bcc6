#pragma once
/// Hits on instanced geometry (docs/rendering-model.md, "Instances"): a hit
/// with an instance reads its prototype's vertices through the instance's
/// transform, computed exactly as flattening computes them, so a traced
/// instance and its flattened copy give the same bits. Plain data: no OSG.
#include <cmath>
#include <cstdint>

#include "core/scene/scene.h"

namespace specula {

constexpr uint32_t kNoInstance = ~0u;

/// `local` times the affine matrix `m` (AffineMatrix: OSG's row vector
/// times matrix, as osg::Matrixd::preMult computes it; its division by w is
/// by exactly 1 for an affine matrix), minus `origin`, rounded to float: the
/// scene-frame point flattening makes of the vertex.
Vec3 instancePoint(const double m[12], Vec3d local, Vec3d origin);
/// A file normal under the linear part `inv` (InstanceRecord::inverse) of
/// the inverse of the local-to-world matrix, used transposed (flattening's
/// normal matrix), normalised.
Vec3 instanceNormal(const double inv[9], Vec3 n, NormalSizing sizing = NormalSizing::Normalized);
/// The AffineMatrix of an OSG matrix `m` (row-major, 16 elements) whose
/// last column is (0, 0, 0, 1), and the 3 x 3 linear part of one.
AffineMatrix affinePart(const double m[16]);
void linearPart(const double m[16], double out[9]);

/// What Embree makes of an instance's matrix: it rounds the affine matrix
/// to float, inverts its linear part L in float, and traces each world ray
/// in the prototype's frame as (L^-1 (o - T), L^-1 d), asserting (in
/// Debian's build) that this ray is one it can traverse, within 1.844e18.
/// `linear` is the largest row sum of |L^-1| (computed in double from the
/// float L), `offset` that times the translation's largest scene-frame
/// component, `largest` the largest element of L and of L^-1; all
/// infinite for a singular L.
struct InstanceReach {
    double linear = 0, offset = 0, largest = 0;
};
InstanceReach instanceReach(const AffineMatrix& toWorld, Vec3d origin);
/// Whether a matrix of that reach is traced as an instance: L and L^-1
/// within 1e9 (so Embree's float determinant, cofactors and inverse stay
/// in range) and `offset` within 1e17 (world rays out to about 5e8 from the
/// scene origin stay traceable in its frame).
bool instanceTraceable(const InstanceReach& r);
/// Why the local-to-world matrix `m` (OSG's, 16 elements) of a path cannot
/// be an instance's ("is projective or not finite", "is singular or scaled
/// beyond what an instance traces"), or null when it can: the one rule of
/// extraction, which flattens such a path, and of moveInstances, which then
/// refuses (docs/rendering-model.md, "Instances").
const char* instanceMatrixRefusal(const double m[16], Vec3d origin);

/// Whether GL lights every vertex of a copy under local-to-world `m` (OSG's,
/// 16 elements) with a unit normal: GL_NORMALIZE on; or unit file normals
/// (`unitFileNormals`) under GL_RESCALE_NORMAL and a uniformly scaled linear
/// part, or under an orthonormal one (no scale). Where not, the scene has
/// SceneFeatures::scaledNormals (docs/rendering-model.md, "Normal lengths").
bool instanceNormalsUnit(const double m[16], NormalSizing sizing, bool unitFileNormals);
/// A normal length GL's lighting cannot tell from 1 (1e-4 of a 255 step is 0.03).
inline bool unitLength(double len) {
    return std::fabs(len - 1.0) <= 1e-4;
}
/// The lighting normal GL uses for file normal `n` whose transformed normal
/// (the inverse's linear part, transposed, in double) is (wx, wy, wz), given
/// its unit direction `unit`: `unit` where GL's length is 1 (or not finite: Ng
/// when shading), else `unit` times that length (0 for a zero normal), and
/// `scaled` set. The one rule of flattening and of instance hits, so both
/// give the same bits.
inline Vec3 atGlLength(Vec3 unit, double wx, double wy, double wz, Vec3 n, NormalSizing sizing, bool& scaled) {
    const double len = sizing == NormalSizing::Normalized ? 1.0
                       : sizing == NormalSizing::Rescaled ? length(Vec3d(n))
                                                          : length(Vec3d(wx, wy, wz));
    if (!std::isfinite(len) || unitLength(len)) return unit;
    scaled = true;
    return len > 0.0 ? unit * float(len) : Vec3(0.f);
}

/// The three scene-frame vertices of triangle `prim` (flat: of
/// RenderScene::triangles; instanced: of RenderScene::protoTriangles).
void trianglePositions(const RenderScene& s, uint32_t prim, uint32_t instance, Vec3 p[3]);
/// (v1 - v0) x (v2 - v0) of those vertices, not normalised: a
/// negative-determinant instance flips it as GL's winding flips.
Vec3 hitGeometricNormal(const RenderScene& s, uint32_t prim, uint32_t instance);

/// Everything surfaceHit reads of a hit triangle, in the scene frame.
struct HitTriangle {
    Vec3 p[3], n[3];
    Vec2 uv[3];
    Vec4 c[3];
};
void fetchInstanceTriangle(const RenderScene& s, uint32_t prim, uint32_t instance, HitTriangle& out);
/// The same for either kind: fetchInstanceTriangle, or with kNoInstance
/// flat triangle `prim`'s vertices as RenderScene holds them.
void fetchTriangle(const RenderScene& s, uint32_t prim, uint32_t instance, HitTriangle& out);

/// The triangles of drawable `d`, flat or instanced (its prototype's, through
/// its instance): how many, and triangle i in the scene frame with the prim
/// and instance a hit on it carries. What a figure sampled over a drawable's
/// triangles reads (the GL-difference warnings).
uint32_t drawableTriangleCount(const RenderScene& s, const DrawableRecord& d);
void fetchDrawableTriangle(const RenderScene& s, const DrawableRecord& d, uint32_t i, HitTriangle& out, uint32_t& prim,
                           uint32_t& instance);

inline uint32_t hitMaterial(const RenderScene& s, uint32_t prim, uint32_t instance) {
    return instance == kNoInstance ? s.triangleMaterial[prim] : s.instances[instance].material;
}
inline uint32_t hitDrawable(const RenderScene& s, uint32_t prim, uint32_t instance) {
    return instance == kNoInstance ? s.triangleSource[prim].drawable : s.instances[instance].drawable;
}
/// The triangle's source with the drawable of its path.
/// (An instance's: the primitive set from RenderScene::protoSetRuns, the
/// index its ordinal in the prototype.)
TriangleSource hitSource(const RenderScene& s, uint32_t prim, uint32_t instance);

/// The hit's t, u, v recomputed from the scene-frame vertices in double
/// (Moller-Trumbore), the one formula for flat and instanced hits, so the
/// two give the same answer whatever frame the accelerator intersected in.
/// Leaves them as they are for a degenerate triangle.
void refineHit(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& org, const Vec3& dir, float& t, float& u,
               float& v);

/// Bytes of the prototype and instance arrays, the instance matrices
/// included (geometry_bytes).
uint64_t instancingBytes(const RenderScene& s);

}  // namespace specula
