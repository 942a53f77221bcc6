#pragma once
/// Copies of a scene graph that keep its sharing (docs/rendering-model.md,
/// "Instances"). osg::CopyOp copies an object once per reference to it: a
/// Geode under 1,024 transforms becomes 1,024 Geodes, and the copy, no
/// longer shared, is flattened by extraction. SharingCopyOp copies each
/// object once and hands that copy to every later reference, so the copy has
/// the source's shape (a node with N parents has N copied parents).
#include <osg/CopyOp>
#include <osg/Node>
#include <osg/ref_ptr>
#include <unordered_map>
#include <vector>

namespace specula {

/// An osg::CopyOp with the same flags semantics (an object of a kind the
/// flags do not deep-copy stays shared with the source) that memoises every
/// copy it makes: one copy per source object, whatever the number of
/// references to it. One instance per copy of a graph (the memo holds the
/// copies until it goes). An object a class copies without going through the
/// copy op (osg::Object's user-data container) is copied as osg::CopyOp does.
class SharingCopyOp : public osg::CopyOp {
public:
    explicit SharingCopyOp(CopyFlags flags) : osg::CopyOp(flags) {}

    osg::Referenced* operator()(const osg::Referenced* ref) const override;
    osg::Object* operator()(const osg::Object* obj) const override;
    osg::Node* operator()(const osg::Node* node) const override;
    osg::Drawable* operator()(const osg::Drawable* drawable) const override;
    osg::StateSet* operator()(const osg::StateSet* stateset) const override;
    osg::StateAttribute* operator()(const osg::StateAttribute* attr) const override;
    osg::Texture* operator()(const osg::Texture* text) const override;
    osg::Image* operator()(const osg::Image* image) const override;
    osg::Array* operator()(const osg::Array* array) const override;
    osg::PrimitiveSet* operator()(const osg::PrimitiveSet* primitives) const override;
    osg::Shape* operator()(const osg::Shape* shape) const override;
    osg::Uniform* operator()(const osg::Uniform* uniform) const override;
    osg::Callback* operator()(const osg::Callback* callback) const override;
    osg::StateAttributeCallback* operator()(const osg::StateAttributeCallback* callback) const override;
    osg::UniformCallback* operator()(const osg::UniformCallback* callback) const override;

    /// The copy made of `source` (null when it was not copied).
    osg::Referenced* copyOf(const osg::Referenced* source) const;
    /// Objects copied so far.
    size_t copies() const { return m_copies.size(); }

private:
    template <class T, class Copy>
    T* memo(const T* source, Copy copy) const;
    // Keyed by the most-derived object's address: one object reached through
    // two overloads (a Drawable as a Node) is one entry.
    mutable std::unordered_map<const void*, osg::ref_ptr<osg::Referenced>> m_copies;
};

/// What a snapshot of the workbench copies: everything an edit changes
/// (nodes, drawables, state sets and attributes, textures, user data,
/// callbacks); vertex arrays, primitive sets, shapes, uniforms and images
/// stay shared with the source.
constexpr osg::CopyOp::CopyFlags kEditableCopyFlags =
    osg::CopyOp::DEEP_COPY_NODES | osg::CopyOp::DEEP_COPY_DRAWABLES | osg::CopyOp::DEEP_COPY_STATESETS |
    osg::CopyOp::DEEP_COPY_STATEATTRIBUTES | osg::CopyOp::DEEP_COPY_TEXTURES | osg::CopyOp::DEEP_COPY_USERDATA |
    osg::CopyOp::DEEP_COPY_CALLBACKS;

/// A copy of `root` (null for null) by SharingCopyOp with `flags`: each
/// object the flags deep-copy is copied once, and a node, drawable, state
/// set, texture ... reached by several references in `root` is one object
/// reached by as many in the copy.
osg::ref_ptr<osg::Node> copySharedGraph(const osg::Node* root, osg::CopyOp::CopyFlags flags);
/// The same, and `followed[i]` the copy of `follow[i]` (null when the copy
/// does not hold one: a node not below `root`, or one the flags share).
osg::ref_ptr<osg::Node> copySharedGraph(const osg::Node* root, osg::CopyOp::CopyFlags flags,
                                        const std::vector<const osg::Node*>& follow,
                                        std::vector<osg::ref_ptr<osg::Node>>& followed);

}  // namespace specula
