#pragma once
/// What every graph is checked for before OSG's own recursive traversals walk
/// it, and how a node is named in messages. Shared by the loader (every load
/// checks the graph it read) and extraction (which checks again and names
/// nodes in its warnings), so neither includes the other.
#include <cstddef>
#include <cstdint>
#include <osg/Image>
#include <osg/Node>
#include <osg/StateSet>
#include <osg/Texture>
#include <string>
#include <vector>

namespace specula {

/// "root/room/floor[Geometry]": names along the path, class names where
/// unnamed. `nameEnds`, when given, receives where each name ends.
std::string nodePathString(const osg::NodePath& path, std::vector<uint32_t>* nameEnds = nullptr);
/// One node's name in those paths: its name, or "[Class]" when unnamed.
std::string nodeName(const osg::Node& n);

/// Calls `fn` with each texture image pointer of `ss` (every unit, every
/// texture, every image slot), as OSG stores it: possibly of another type
/// (see mistypedTextureImage). Stops when `fn` returns false.
template <class Fn>
void forEachTextureImage(const osg::StateSet* ss, Fn fn) {
    if (!ss) return;
    for (const auto& unit : ss->getTextureAttributeList())
        for (const auto& attr : unit) {
            const osg::Texture* tex = attr.second.first.valid() ? attr.second.first->asTexture() : nullptr;
            for (unsigned i = 0; tex && i < tex->getNumImages(); ++i)
                if (const osg::Image* img = tex->getImage(i))
                    if (!fn(img)) return;
        }
}

/// Refuses a graph that OSG's own (recursive) traversals could not walk: a
/// node that contains itself (the .osgt reader resolves UniqueID references
/// without checking, so a corrupt file can make a group its own child),
/// nesting deeper than kMaxGraphDepth, or shared subgraphs that expand to
/// more than kMaxGraphInstances node instances, or a texture whose image
/// reference names an object of another type (the same reader's doing;
/// such a graph cannot be destroyed safely, so it is kept alive, reachable,
/// until the process ends). Iterative, so it cannot
/// overflow the stack itself. A cyclic graph has its back edges cut before
/// the error is thrown, so reference counting can free it. Throws specula::Error naming the node path.
/// Every load runs it; so does extraction.
constexpr size_t kMaxGraphDepth = 1000;
constexpr size_t kMaxGraphInstances = 10'000'000;
void checkGraphStructure(osg::Node* root, const std::string& file);

}  // namespace specula
