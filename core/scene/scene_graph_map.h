#pragma once
/// The way back from a RenderScene to the OSG graph it was extracted from:
/// for every DrawableRecord (same index) the osg::Drawable and its node path,
/// and the root that keeps them alive. Kept beside the RenderScene (which is
/// plain data the tracer reads) by what needs OSG objects: the OSG
/// accelerators (core/accel/osg_accel.h), the GUI's picking, selection and
/// highlight, and the tests that edit the graph they rendered.
#include <cstdint>
#include <osg/Drawable>
#include <osg/Node>
#include <osg/ref_ptr>
#include <vector>

#include "core/scene/scene.h"

namespace specula {

/// One extracted osg::Drawable.
struct DrawableLink {
    osg::ref_ptr<osg::Drawable> drawable;
    osg::NodePath nodePath;  // root .. drawable (raw pointers; the binding holds the root)
};

struct SceneGraphBinding {
    osg::ref_ptr<osg::Node> root;
    std::vector<DrawableLink> drawables;  // parallel to RenderScene::drawables

    /// The drawable render triangle `tri` of `scene` came from.
    const DrawableLink& forTriangle(const RenderScene& scene, uint32_t tri) const {
        return drawables[scene.triangleSource[tri].drawable];
    }
    /// The drawable of a hit on triangle `tri` of instance `instance` (~0u: flat).
    const DrawableLink& forHit(const RenderScene& scene, uint32_t tri, uint32_t instance) const {
        return instance == ~0u ? forTriangle(scene, tri) : drawables[scene.instances[instance].drawable];
    }
};

}  // namespace specula
