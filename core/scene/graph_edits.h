#pragma once
/// Edits of the OSG graph that the workbench and the Python module make: lights
/// (find, enable, add, remove), the material in effect for a node, the
/// `Photorealism: Material.<key>` strings of a node, and saving the graph as
/// .osgt atomically. What the GL view shows and what extraction reads are
/// the same graph, so one edit changes both.
#include <osg/LightSource>
#include <osg/Material>
#include <osg/Matrixd>
#include <osg/Node>
#include <osg/Quat>
#include <osg/StateSet>
#include <osg/Transform>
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

/// Transform edits. An edit is a description, "transform node X gets local
/// matrix M", applied to the graph by applyTransformEdit; a front end then
/// decides what to re-prepare (the workbench: Session::applyTransformEdit).
/// Editable: osg::MatrixTransform (the matrix is set) and
/// osg::PositionAttitudeTransform (position, attitude and scale are set from
/// M, its pivot kept). Matrices are OSG's: row vectors, v' = v * M.
struct TransformEdit {
    osg::ref_ptr<osg::Transform> node;
    osg::Matrixd matrix;  // the new local matrix (its parent's frame, or the world for ABSOLUTE_RF)
};

/// A MatrixTransform or PositionAttitudeTransform (what applyTransformEdit can set).
bool isEditableTransform(const osg::Node* node);
/// The nearest editable transform on `path` at or above its end (null: none),
/// and the path from the root to it.
osg::Transform* nearestEditableTransform(const osg::NodePath& path, osg::NodePath* pathToIt = nullptr);
/// The transform's own local matrix (for ABSOLUTE_RF: its world matrix).
osg::Matrixd localMatrix(const osg::Transform& t);

/// A local matrix as scale, then rotation, then translation (M = S * R * T).
struct TransformParts {
    osg::Vec3d translation;
    osg::Quat rotation;
    osg::Vec3d scale{1, 1, 1};
};
/// Splits M into parts; false when it is not S * R * T (a shear, or a
/// non-uniform scale along turned axes), which the parts cannot hold.
bool decomposeTransform(const osg::Matrixd& m, TransformParts& out);
osg::Matrixd composeTransform(const TransformParts& parts);
/// Rotation from degrees about X, then Y, then Z (each about the parent's
/// fixed axes: osg::Matrix::rotate(x, X_AXIS, y, Y_AXIS, z, Z_AXIS)), and back
/// (Y in [-90, 90]; at +-90 the X angle is 0).
osg::Quat rotationFromEuler(const osg::Vec3d& degrees);
osg::Vec3d eulerFromRotation(const osg::Quat& q);

/// Throws specula::Error naming the node and the part ("scale z is 0") when
/// the parts cannot make a transform: a non-finite value or a scale of 0.
void checkTransformParts(const osg::Node& node, const TransformParts& parts);
/// Throws specula::Error naming the node and the problem when `edit` cannot
/// be applied: not an editable transform, a non-finite element, a singular
/// matrix (a scale of 0), or a sheared matrix for a PositionAttitudeTransform.
void validateTransformEdit(const TransformEdit& edit);
/// Validates, then sets the node's matrix. Nothing changes when it throws.
void applyTransformEdit(const TransformEdit& edit);
/// The local matrix that moves the subtree of the transform at the end of
/// `pathToTransform`, whose local matrix is `local`, by `worldDelta` in world
/// coordinates (a drag in a view).
osg::Matrixd translatedInWorld(const osg::NodePath& pathToTransform, const osg::Matrixd& local,
                               const osg::Vec3d& worldDelta);

}  // namespace specula
