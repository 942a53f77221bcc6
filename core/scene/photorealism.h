#pragma once
/// The `Photorealism: Material.<key> <values>` flags (docs/rendering-model.md, section 2),
/// read from an OSG object's user-data container (its description list and
/// its string user values). The nearest object on the path from the drawable
/// up to the root that sets a key wins, key by key.
#include <optional>
#include <osg/Node>
#include <string>
#include <vector>

#include "core/base/vec.h"

namespace specula {

struct PhotorealismFlags {
    std::optional<Vec3> reflectiveColor;
    std::optional<bool> castShadow;
    std::optional<float> refractiveIndex;
    std::optional<Vec3> transmissiveColor;

    /// Fills in every key this object leaves unset from `parent`.
    void inheritFrom(const PhotorealismFlags& parent);
    bool empty() const { return !reflectiveColor && !castShadow && !refractiveIndex && !transmissiveColor; }
};

/// Parses one string. Returns false when it is not a Photorealism string at
/// all. Throws specula::Error (message prefixed with `where`) when it is one
/// with a known key and malformed values; unknown keys are reported through
/// `warnings` and otherwise ignored.
bool parsePhotorealismString(const std::string& text, const std::string& where, PhotorealismFlags& flags,
                             std::vector<std::string>* warnings);

/// The flags set directly on `object` (not inherited).
PhotorealismFlags readPhotorealismFlags(const osg::Object& object, const std::string& where,
                                        std::vector<std::string>* warnings);

/// The flags in effect for the last node of `path` (nearest wins).
PhotorealismFlags effectivePhotorealismFlags(const osg::NodePath& path, const std::string& where,
                                             std::vector<std::string>* warnings);

}  // namespace specula
