#pragma once
/// Edits of the OSG graph that the workbench and the Python module make: lights
/// (find, enable, add, remove), the material in effect for a node, the
/// `Photorealism: Material.<key>` strings of a node, and saving the graph as
/// .osgt atomically. What the GL view shows and what extraction reads are
/// the same graph, so one edit changes both.
#include <osg/LightSource>
#include <osg/Material>
#include <osg/Node>
#include <osg/StateSet>
#include <string>
#include <vector>

namespace specula {

constexpr int kMaxGlLights = 8;

struct LightNode {
    osg::ref_ptr<osg::LightSource> source;
    osg::NodePath path;      // root .. source
    std::string pathString;  // as extraction names the light (nodePathString)
};

/// Every LightSource under `root` that extraction would visit (active children).
std::vector<LightNode> findLights(osg::Node* root);

/// Whether the root turns GL_LIGHTn on (the root's mode is ON and not OFF|OVERRIDE).
bool lightEnabledAtRoot(osg::Node* root, int lightNum);
/// Enabling sets GL_LIGHTn ON at the root; disabling sets it OFF|OVERRIDE there,
/// which switches the light off for every geometry not PROTECTED against it,
/// in the GL view and in extraction alike.
void setLightEnabledAtRoot(osg::Node* root, int lightNum, bool on);

/// Adds a positional light under the root (which must be a Group) with the
/// lowest GL light number no LightSource uses, and enables it at the root.
/// Throws specula::Error when the root is not a group or all 8 numbers are taken.
osg::LightSource* addLight(osg::Node* root, const osg::Vec4& position);
/// Removes the LightSource from all its parents; when no other LightSource
/// uses its number, the root's GL_LIGHTn mode goes too.
void removeLight(osg::Node* root, osg::LightSource* source);

/// The osg::Material in effect at the end of `path` (OSG's OVERRIDE /
/// PROTECTED inheritance), with the node whose StateSet holds it.
struct MaterialSlot {
    osg::Material* material = nullptr;  // null: GL's default material is in effect
    osg::Node* owner = nullptr;
    bool overridden = false;  // a parent's OVERRIDE forces it
};
MaterialSlot effectiveMaterial(const osg::NodePath& path);
/// Gives `node` its own Material, initialised to the one in effect at `path`
/// (or GL's defaults with colour mode AMBIENT_AND_DIFFUSE, OSG's default).
osg::Material* addMaterial(const osg::NodePath& path);

/// The key of a Photorealism string ("reflectiveColor" for
/// "Photorealism: Material.reflectiveColor 1 1 1"), or "" when it is not one.
std::string photorealismKey(const std::string& text);
/// Sets `Photorealism: Material.<key> <values>` on the object's description
/// list, replacing any string (description or string user value) with that key.
void setPhotorealismValue(osg::Object& object, const std::string& key, const std::string& values);
/// Removes every string with that key. Returns true when one was removed.
bool removePhotorealismValue(osg::Object& object, const std::string& key);

/// Writes the graph as .osgt: to a temporary file in the same folder, then
/// renamed over `path`. Throws specula::Error naming the file on failure,
/// leaving any existing file untouched. Kd-trees the kdtree accelerator
/// attached to drawables are left out of the file (taken off while it is
/// written: nothing may trace the graph meanwhile).
void saveSceneAtomic(osg::Node* root, const std::string& path);

/// Total triangles of a graph's drawables, counted the way extraction
/// counts them (TriangleIndexFunctor), for nodes outside the extraction.
size_t countTriangles(osg::Node* node);

}  // namespace specula
