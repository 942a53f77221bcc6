#pragma once
/// Extraction of the texture units beyond one plain 2D unit: every unit's
/// texture (2D or cube map), TexEnv or TexEnvCombine, TexGen and TexMat, as
/// inherited through the graph (docs/rendering-model.md, section 6). Internal
/// to core/scene (extract.cpp); OSG types.
#include <array>
#include <map>
#include <osg/Array>
#include <osg/Plane>
#include <osg/StateSet>
#include <osg/TexEnv>
#include <osg/Texture>
#include <string>
#include <vector>

#include "core/scene/scene.h"
#include "core/scene/state_inherit.h"

namespace specula {

constexpr int kMaxTexUnits = 8;

/// osg::TexEnv's mode as the tracer names it (unit 0 and every other unit).
TexEnvMode toTexEnvMode(osg::TexEnv::Mode m);

/// The texture state of every unit in effect at a node, with OSG's
/// OVERRIDE / PROTECTED inheritance.
struct TexUnitsFrame {
    using Slot = StateSlot;
    struct Unit {
        Slot texture, texEnv, texGen, texMat;
        Slot tex2D, cube, genS, genT, genR, genQ;
    };
    Unit unit[kMaxTexUnits];
    bool any = false;  // some state set named a unit above 0, a TexGen, a TexMat or a cube map
};

void applyTexUnits(TexUnitsFrame& f, const osg::StateSet* ss);

/// Builds the units of materials, converts their textures and writes the
/// per-vertex coordinates units read (RenderScene::texCoords).
class TexUnitExtractor {
public:
    TexUnitExtractor(RenderScene& scene, size_t maxTexels) : m_scene(scene), m_maxTexels(maxTexels) {}

    /// Whether the frame needs more than the one-unit path (Material::texture).
    bool needsUnits(const TexUnitsFrame& f) const;
    /// A key that tells apart frames whose units differ (for material sharing).
    std::vector<const void*> key(const TexUnitsFrame& f) const;
    /// Fills m.firstUnit / unitCount from the frame (textures converted once).
    void build(const TexUnitsFrame& f, Material& m, const std::string& at);
    /// After a vertex of geometry `g` (vertex index `idx`, object-space
    /// position `obj`) with material `m` was appended to the scene.
    void emitVertex(const Material& m, const osg::Geometry& g, unsigned idx, const osg::Vec3d& obj);
    /// The same for scene vertex `vertex` (increasing from call to call),
    /// for vertices written in place rather than appended.
    void emitVertexAt(const Material& m, const osg::Geometry& g, unsigned idx, const osg::Vec3d& obj, size_t vertex);
    /// Pads every filled coordinate array to the vertex count.
    void finish();

private:
    int textureFor(const osg::Texture* tex, bool cube, const std::string& at);
    RenderScene& m_scene;
    size_t m_maxTexels;
    std::map<std::pair<const osg::Texture*, bool>, int> m_textureIds;
    std::vector<std::array<osg::Plane, 4>> m_planes;  // TexGen planes, beside RenderScene::texUnits
};

}  // namespace specula
