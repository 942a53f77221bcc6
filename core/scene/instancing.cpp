#include "core/scene/instancing.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

namespace specula {

Vec3 instancePoint(const double m[12], Vec3d l, Vec3d origin) {
    // osg::Matrixd::preMult, term for term (m[3 * row + col] is _mat[row][col]);
    // its w is 0 * x + 0 * y + 0 * z + 1, exactly 1, so the division is left out.
    const Vec3d w{m[0] * l.x + m[3] * l.y + m[6] * l.z + m[9], m[1] * l.x + m[4] * l.y + m[7] * l.z + m[10],
                  m[2] * l.x + m[5] * l.y + m[8] * l.z + m[11]};
    return (w - origin).toFloat();
}

Vec3 instanceNormal(const double inv[9], Vec3 n, NormalSizing sizing) {
    // osg::Matrixd::transform3x3(inverse, n): the inverse transposed.
    const double x = n.x, y = n.y, z = n.z;
    const double wx = inv[0] * x + inv[1] * y + inv[2] * z;
    const double wy = inv[3] * x + inv[4] * y + inv[5] * z;
    const double wz = inv[6] * x + inv[7] * y + inv[8] * z;
    bool scaled = false;  // the scene's flag was set by extraction (instanceNormalsUnit)
    return atGlLength(normalize(Vec3(float(wx), float(wy), float(wz))), wx, wy, wz, n, sizing, scaled);
}

AffineMatrix affinePart(const double m[16]) {
    AffineMatrix a;
    for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 3; ++col) a[3 * size_t(row) + col] = m[4 * row + col];
    return a;
}

void linearPart(const double m[16], double out[9]) {
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) out[3 * row + col] = m[4 * row + col];
}

InstanceReach instanceReach(const AffineMatrix& a, Vec3d origin) {
    // Embree's column-major L: column k is a[3k .. 3k + 2], as passed.
    double l[3][3];
    for (int k = 0; k < 3; ++k)
        for (int r = 0; r < 3; ++r) l[r][k] = double(float(a[3 * size_t(k) + size_t(r)]));
    const double c00 = l[1][1] * l[2][2] - l[1][2] * l[2][1], c01 = l[1][2] * l[2][0] - l[1][0] * l[2][2],
                 c02 = l[1][0] * l[2][1] - l[1][1] * l[2][0];
    const double det = l[0][0] * c00 + l[0][1] * c01 + l[0][2] * c02;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    InstanceReach out{kInf, kInf, kInf};
    if (!(std::isfinite(det) && det != 0.0)) return out;
    // The adjugate over the determinant, row by row.
    const double inv[3][3] = {
        {c00 / det, (l[0][2] * l[2][1] - l[0][1] * l[2][2]) / det, (l[0][1] * l[1][2] - l[0][2] * l[1][1]) / det},
        {c01 / det, (l[0][0] * l[2][2] - l[0][2] * l[2][0]) / det, (l[0][2] * l[1][0] - l[0][0] * l[1][2]) / det},
        {c02 / det, (l[0][1] * l[2][0] - l[0][0] * l[2][1]) / det, (l[0][0] * l[1][1] - l[0][1] * l[1][0]) / det}};
    double linear = 0, largest = 0;
    for (int r = 0; r < 3; ++r) {
        double sum = 0;
        for (int k = 0; k < 3; ++k) {
            sum += std::fabs(inv[r][k]);
            largest = std::fmax(largest, std::fmax(std::fabs(inv[r][k]), std::fabs(l[r][k])));
        }
        linear = std::fmax(linear, sum);
    }
    const double t =
        std::fmax(std::fabs(double(float(a[9] - origin.x))),
                  std::fmax(std::fabs(double(float(a[10] - origin.y))), std::fabs(double(float(a[11] - origin.z)))));
    if (!(std::isfinite(linear) && std::isfinite(largest) && std::isfinite(t))) return out;
    return {linear, linear * t, largest};
}

bool instanceTraceable(const InstanceReach& r) {
    return r.largest <= 1e9 && r.offset <= 1e17;
}

const char* instanceMatrixRefusal(const double m[16], Vec3d origin) {
    // Embree's instances are affine; a projective matrix is flattened.
    bool ok = m[3] == 0.0 && m[7] == 0.0 && m[11] == 0.0 && m[15] == 1.0;
    for (int k = 0; k < 16 && ok; ++k) ok = std::isfinite(m[k]);
    if (!ok) return "is projective or not finite";
    if (!instanceTraceable(instanceReach(affinePart(m), origin)))
        return "is singular or scaled beyond what an instance traces";
    return nullptr;
}

bool instanceNormalsUnit(const double m[16], NormalSizing sizing, bool unitFileNormals) {
    if (sizing == NormalSizing::Normalized) return true;
    if (!unitFileNormals) return false;
    // Rows 0-2 of the linear part: orthogonal, and of unit length (or, rescaled, of one length).
    double len2[3];
    for (int r = 0; r < 3; ++r)
        len2[r] = m[4 * r] * m[4 * r] + m[4 * r + 1] * m[4 * r + 1] + m[4 * r + 2] * m[4 * r + 2];
    const double scale2 = sizing == NormalSizing::Rescaled ? len2[0] : 1.0;
    if (!(scale2 > 0.0)) return false;
    for (int r = 0; r < 3; ++r) {
        if (!unitLength(len2[r] / scale2)) return false;
        for (int c = r + 1; c < 3; ++c) {
            const double d = m[4 * r] * m[4 * c] + m[4 * r + 1] * m[4 * c + 1] + m[4 * r + 2] * m[4 * c + 2];
            if (!(std::fabs(d) <= 1e-4 * scale2)) return false;
        }
    }
    return true;
}

void trianglePositions(const RenderScene& s, uint32_t prim, uint32_t instance, Vec3 p[3]) {
    if (instance == kNoInstance) {
        const auto& tri = s.triangles[prim];
        for (int k = 0; k < 3; ++k) p[k] = s.positions[tri[k]];
        return;
    }
    const auto& tri = s.protoTriangles[prim];
    for (int k = 0; k < 3; ++k) p[k] = instancePoint(s.instanceMatrix(instance), s.protoPositions[tri[k]], s.origin);
}

Vec3 hitGeometricNormal(const RenderScene& s, uint32_t prim, uint32_t instance) {
    if (instance == kNoInstance) return s.geometricNormal(prim);
    Vec3 p[3];
    trianglePositions(s, prim, instance, p);
    return cross(p[1] - p[0], p[2] - p[0]);
}

void fetchInstanceTriangle(const RenderScene& s, uint32_t prim, uint32_t instance, HitTriangle& out) {
    const InstanceRecord& in = s.instances[instance];
    const bool colored = s.prototypes[in.prototype].colored;
    const auto& tri = s.protoTriangles[prim];
    const double* toWorld = s.instanceMatrix(instance);
    for (int k = 0; k < 3; ++k) {
        const uint32_t v = tri[k];
        out.p[k] = instancePoint(toWorld, s.protoPositions[v], s.origin);
        out.n[k] = instanceNormal(in.inverse, s.protoNormals[v], s.materials[in.material].normals);
        out.uv[k] = s.protoUvs[v];
        out.c[k] = colored ? s.protoColors[v] : in.color;
    }
}

uint32_t drawableTriangleCount(const RenderScene& s, const DrawableRecord& d) {
    if (d.instance == DrawableRecord::kNotInstanced) return d.triangleCount;
    return d.instance < s.instances.size() ? s.prototypes[s.instances[d.instance].prototype].triangleCount : 0;
}

void fetchTriangle(const RenderScene& s, uint32_t prim, uint32_t instance, HitTriangle& out) {
    if (instance != kNoInstance) {
        fetchInstanceTriangle(s, prim, instance, out);
        return;
    }
    const auto& tri = s.triangles[prim];
    for (int k = 0; k < 3; ++k) {
        out.p[k] = s.positions[tri[k]];
        out.n[k] = s.normals[tri[k]];
        out.uv[k] = s.uvs[tri[k]];
        out.c[k] = s.colors[tri[k]];
    }
}

void fetchDrawableTriangle(const RenderScene& s, const DrawableRecord& d, uint32_t i, HitTriangle& out, uint32_t& prim,
                           uint32_t& instance) {
    const bool instanced = d.instance != DrawableRecord::kNotInstanced;
    instance = instanced ? d.instance : kNoInstance;
    prim = (instanced ? s.prototypes[s.instances[d.instance].prototype].firstTriangle : d.firstTriangle) + i;
    fetchTriangle(s, prim, instance, out);
}

void refineHit(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& org, const Vec3& dir, float& t, float& u,
               float& v) {
    const double e1x = double(p1.x) - p0.x, e1y = double(p1.y) - p0.y, e1z = double(p1.z) - p0.z;
    const double e2x = double(p2.x) - p0.x, e2y = double(p2.y) - p0.y, e2z = double(p2.z) - p0.z;
    const double dx = dir.x, dy = dir.y, dz = dir.z;
    // p = d x e2, det = e1 . p
    const double px = dy * e2z - dz * e2y, py = dz * e2x - dx * e2z, pz = dx * e2y - dy * e2x;
    const double det = e1x * px + e1y * py + e1z * pz;
    if (!(std::fabs(det) > 0.0) || !std::isfinite(det)) return;
    const double inv = 1.0 / det;
    const double sx = double(org.x) - p0.x, sy = double(org.y) - p0.y, sz = double(org.z) - p0.z;
    const double uu = (sx * px + sy * py + sz * pz) * inv;
    // q = s x e1
    const double qx = sy * e1z - sz * e1y, qy = sz * e1x - sx * e1z, qz = sx * e1y - sy * e1x;
    const double vv = (dx * qx + dy * qy + dz * qz) * inv;
    const double tt = (e2x * qx + e2y * qy + e2z * qz) * inv;
    if (!std::isfinite(uu) || !std::isfinite(vv) || !std::isfinite(tt)) return;
    u = float(uu);
    v = float(vv);
    t = float(tt);
}

TriangleSource hitSource(const RenderScene& s, uint32_t prim, uint32_t instance) {
    if (instance == kNoInstance) return s.triangleSource[prim];
    const InstanceRecord& in = s.instances[instance];
    TriangleSource src;
    src.drawable = in.drawable;
    src.primitiveIndex = prim - s.prototypes[in.prototype].firstTriangle;
    const auto run = std::upper_bound(s.protoSetRuns.begin(), s.protoSetRuns.end(), prim,
                                      [](uint32_t t, const ProtoSetRun& r) { return t < r.firstTriangle; });
    src.primitiveSet = run == s.protoSetRuns.begin() ? 0 : std::prev(run)->primitiveSet;
    return src;
}

uint64_t instancingBytes(const RenderScene& s) {
    auto bytes = [](const auto& v) { return uint64_t(v.size()) * sizeof(v[0]); };
    return bytes(s.prototypes) + bytes(s.instances) + bytes(s.protoPositions) + bytes(s.protoNormals) +
           bytes(s.protoUvs) + bytes(s.protoColors) + bytes(s.protoTriangles) + bytes(s.protoSetRuns) +
           (s.instanceToWorld ? bytes(*s.instanceToWorld) : 0);
}

}  // namespace specula
