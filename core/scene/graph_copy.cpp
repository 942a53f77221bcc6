#include "core/scene/graph_copy.h"

#include <osg/Array>
#include <osg/Callback>
#include <osg/Drawable>
#include <osg/Image>
#include <osg/PrimitiveSet>
#include <osg/Shape>
#include <osg/StateAttribute>
#include <osg/StateSet>
#include <osg/Texture>
#include <osg/Uniform>

namespace specula {

// The base operator copies (osg::clone with *this, so the copy constructor's
// references come back through these overloads) or shares as the flags say;
// a copy is remembered and every later reference to its source gets it.
// A source shared under one overload and copied under another (flags that
// copy textures but not state attributes) ends with its copy under both.
template <class T, class Copy>
T* SharingCopyOp::memo(const T* source, Copy copy) const {
    if (!source) return nullptr;
    const void* key = dynamic_cast<const void*>(source);
    auto it = m_copies.find(key);
    if (it != m_copies.end())
        if (T* done = dynamic_cast<T*>(it->second.get())) return done;
    T* made = copy(source);
    // The copy constructor may have reached the source again through an
    // overload that forwards here (a Drawable as a Node): one entry either way.
    if (made && made != source) m_copies.emplace(key, made);
    return made;
}

#define SPECULA_SHARING_OVERLOAD(T)                                                     \
    T* SharingCopyOp::operator()(const T* source) const {                               \
        return memo(source, [this](const T* s) { return osg::CopyOp::operator()(s); }); \
    }

SPECULA_SHARING_OVERLOAD(osg::Referenced)
SPECULA_SHARING_OVERLOAD(osg::Object)
SPECULA_SHARING_OVERLOAD(osg::Node)
SPECULA_SHARING_OVERLOAD(osg::Drawable)
SPECULA_SHARING_OVERLOAD(osg::StateSet)
SPECULA_SHARING_OVERLOAD(osg::StateAttribute)
SPECULA_SHARING_OVERLOAD(osg::Texture)
SPECULA_SHARING_OVERLOAD(osg::Image)
SPECULA_SHARING_OVERLOAD(osg::Array)
SPECULA_SHARING_OVERLOAD(osg::PrimitiveSet)
SPECULA_SHARING_OVERLOAD(osg::Shape)
SPECULA_SHARING_OVERLOAD(osg::Uniform)
SPECULA_SHARING_OVERLOAD(osg::Callback)
SPECULA_SHARING_OVERLOAD(osg::StateAttributeCallback)
SPECULA_SHARING_OVERLOAD(osg::UniformCallback)

#undef SPECULA_SHARING_OVERLOAD

osg::Referenced* SharingCopyOp::copyOf(const osg::Referenced* source) const {
    if (!source) return nullptr;
    auto it = m_copies.find(dynamic_cast<const void*>(source));
    return it == m_copies.end() ? nullptr : it->second.get();
}

osg::ref_ptr<osg::Node> copySharedGraph(const osg::Node* root, osg::CopyOp::CopyFlags flags) {
    if (!root) return nullptr;
    const SharingCopyOp op(flags);
    // The root is copied whatever the flags, as Object::clone copies it; no
    // reference below it can reach it again (the graph has no cycles).
    return osg::clone(root, op);
}

osg::ref_ptr<osg::Node> copySharedGraph(const osg::Node* root, osg::CopyOp::CopyFlags flags,
                                        const std::vector<const osg::Node*>& follow,
                                        std::vector<osg::ref_ptr<osg::Node>>& followed) {
    followed.assign(follow.size(), nullptr);
    if (!root) return nullptr;
    const SharingCopyOp op(flags);
    osg::ref_ptr<osg::Node> copy = osg::clone(root, op);
    for (size_t i = 0; i < follow.size(); ++i) {
        if (follow[i] == root)
            followed[i] = copy;  // cloned directly, not through the memo
        else if (follow[i])
            followed[i] = dynamic_cast<osg::Node*>(op.copyOf(follow[i]));
    }
    return copy;
}

}  // namespace specula
