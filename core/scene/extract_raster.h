#pragma once
/// Extraction of GL's per-fragment state (docs/rendering-model.md, "Transparency",
/// "Alpha test", "Culling and flat shading", "Fog"): BlendFunc, BlendEquation,
/// BlendColor, AlphaFunc, CullFace, FrontFace, ShadeModel and Fog with their
/// modes, as core/scene/extract.cpp inherits them down the node path.
#include <osg/PrimitiveSet>
#include <osg/StateAttribute>
#include <string>
#include <vector>

#include "core/scene/scene.h"

namespace specula {

/// The inherited attributes (null: GL's default) and modes of one drawable.
struct RasterSlots {
    const osg::StateAttribute *blendFunc = nullptr, *blendEquation = nullptr, *blendColor = nullptr,
                              *alphaFunc = nullptr, *cullFace = nullptr, *frontFace = nullptr, *shadeModel = nullptr,
                              *fog = nullptr;
    bool blend = false, alphaTest = false, culling = false, fogOn = false;
};

/// Fills m.blend, m.alphaTest, m.cull, m.frontFaceCW, m.flat and m.fog.
void readRasterState(const RasterSlots& slots, Material& m);

/// A key that tells materials with different fragment state apart.
std::string rasterKey(const Material& m);

/// The provoking vertex (GL 2.1, table 2.12) of every triangle that
/// osg::TriangleIndexFunctor makes of `set`, in its order: the last vertex
/// of a triangle, strip or fan triangle, the fourth of a quad (also for the
/// quad's first triangle, which does not contain it), the first of a polygon.
void provokingVertices(const osg::PrimitiveSet& set, std::vector<unsigned>& out);

/// After extraction: drops alpha tests that cannot fail for any fragment
/// the material can produce (its alpha's range from material, vertex
/// colours and texels through the TexEnv), so only geometry whose test can
/// reject pays for the filter; then sets the scene's feature flags.
void finishRasterState(RenderScene& scene);

}  // namespace specula
